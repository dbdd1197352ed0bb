"""Studies: products of axes (positions, robot and controller parameters, wrenches) with the
quantities to compute over them, evaluated on every core or a Dask cluster and written to Zarr
(docs/workspace-and-studies.md).

>>> import cdpr
>>> from cdpr.studies import Study, run_study
>>> robot = cdpr.load_robot("rowc")
>>> study = Study(robot, [[1.5, 0.35, 0.59]], axes={"t_max": [150.0, 200.0]}, wrenches=[0, 12.5, 0, 0, 0, 0],
...               quantities=["so_gain"])
>>> run_study(study).dataset.so_gain.shape
(2, 1)
"""

from cdpr.studies.config import ClosedLoop, STUDY_QUANTITIES, Study, StudyError, load_study, shipped_studies
from cdpr.studies.parameters import PARAMETERS, Parameter
from cdpr.studies.run import TABLE_FORMATS, StudyResult, check_table_path, chunk_shape, run_study

__all__ = ["ClosedLoop", "PARAMETERS", "Parameter", "STUDY_QUANTITIES", "Study", "StudyError", "StudyResult",
           "TABLE_FORMATS", "check_table_path", "chunk_shape", "load_study", "run_study", "shipped_studies"]
