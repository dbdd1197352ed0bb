"""Robot files: shipped models load, and every kind of bad input gives a one-line error naming
the field."""

import re

import numpy as np
import pytest
import yaml

import cdpr
from cdpr.model.robot_file import parse_robot_dict, read_robot_file
from cdpr.model.robot import MODELS_DIR


def rowc_dict() -> dict:
    return yaml.load((MODELS_DIR / "rowc.yaml").read_text(), Loader=cdpr.model.robot_file._Loader)


def load_dict(d: dict) -> cdpr.Robot:
    return cdpr.Robot(parse_robot_dict(d, "test.yaml"))


def test_shipped_models_load_with_the_documented_values():
    assert cdpr.shipped_models() == ["caroca", "cogiro", "ipanema", "planar5", "point5", "rowc", "rowc_pulleys",
                                     "spatial7", "spatial9"]
    rowc = cdpr.load_robot("rowc")
    assert (rowc.n_cables, rowc.dof, rowc.motion_pattern) == (8, 6, "3R3T")
    np.testing.assert_allclose(rowc.ES, 80e9 * 0.75e-6)
    np.testing.assert_allclose(np.diag(rowc.inertia), [0.025, 0.0325, 0.0125])
    assert "APPROXIMATION" in rowc.description
    cogiro = cdpr.load_robot("cogiro")
    np.testing.assert_allclose(cogiro.com, [-0.034, -0.013, 0.264])
    assert cogiro.inertia[0, 2] == 3.012 and cogiro.inertia[1, 2] == -1.539
    assert "ASSUMED" in cogiro.source
    caroca = cdpr.load_robot("caroca")
    assert caroca.exit_points[6, 0] == 1.359 and "1.350" in caroca.source
    for name in ("planar5", "point5"):
        assert cdpr.load_robot(name).redundancy == 2
    pulleys = cdpr.load_robot("rowc_pulleys")  # rowc over 20 mm pulleys, axes up
    assert np.array_equal(pulleys.exit_points, rowc.exit_points) and np.all(pulleys.pulley_radius == 0.02)
    assert np.all(pulleys.pulley_axis == [0.0, 0.0, 1.0]) and "ASSUMED" in pulleys.description + pulleys.source
    assert not any(cdpr.load_robot(n).has_pulleys for n in cdpr.shipped_models() if n != "rowc_pulleys")


def test_load_robot_by_path(tmp_path):
    p = tmp_path / "mine.yaml"
    p.write_text((MODELS_DIR / "rowc.yaml").read_text())
    assert cdpr.load_robot(p).n_cables == 8
    assert cdpr.load_robot(str(p)).name == "rowc"


def test_print_robot_is_readable():
    text = repr(cdpr.load_robot("rowc"))
    assert "Robot 'rowc': 8 cables, motion pattern 3R3T" in text and "mass 3 kg" in text


def mutate(path, value):
    d = rowc_dict()
    target = d
    for key in path[:-1]:
        target = target[key]
    if value is KeyError:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    return d


@pytest.mark.parametrize(
    "path, value, message",
    [
        (("colour",), "red", "top level: unknown key 'colour'"),
        (("cables", 2, "tmax"), 10, r"cables\[2\]: unknown key 'tmax'"),
        (("defaults", "Tmin"), 10, "defaults: unknown key 'Tmin'"),
        (("cables", 1, "exit_point"), [1, 2], r"cables\[1\].exit_point: expected a list of 3 numbers"),
        (("cables", 1, "anchor_point"), [0.1, ".nan", 0], r"cables\[1\].anchor_point\[1\]: expected a number"),
        (("cables", 1, "anchor_point"), [0.1, float("nan"), 0], r"cables\[1\].anchor_point: not a finite number"),
        (("home_pose",), [1, 2, 3], r"home_pose \(3R3T coordinates\): expected a list of 6 numbers"),
        (("cables", 3, "t_min"), 250.0, r"cables\[3\].t_min: t_min = 250 > t_max = 200"),
        (("cables", 0, "t_min"), -1.0, r"cables\[0\].t_min: must be >= 0"),
        (("cables", 5, "EA"), 0.0, r"cables\[5\]: E S must be > 0"),
        (("defaults", "EA"), 6e4, "defaults: give either E and S or EA, not both"),
        (("defaults", "E"), -1.0, r"^test.yaml: defaults: E S must be > 0"),  # named as written, not cables[0]
        (("defaults", "t_max"), float("inf"), r"^test.yaml: defaults.t_max: not a finite number \(inf\)"),
        (("defaults", "l_extra"), -1.0, r"^test.yaml: defaults.l_extra: must be >= 0"),
        (("defaults", "S"), KeyError, "defaults: E and S go together"),
        (("motion_pattern",), "6DOF", "motion_pattern: expected one of 3R3T, 1R2T, 3T, 2T"),
        (("platform", "mass"), "heavy", "platform.mass: expected a number"),
        (("platform", "inertia"), KeyError, "platform.inertia: required for motion pattern 3R3T"),
        (("name",), KeyError, "name: required key is missing"),
        (("cables",), [], "cables: expected a non-empty list"),
        (("defaults", "t_max"), KeyError, r"cables\[0\].t_max: not given, and defaults has no t_max"),
        (("gravity",), [0, 0], "gravity: expected a list of 3 numbers"),
        (("platform", "inertia"), [0.025, -5.0, 0.0125], "platform.inertia: must be positive semi-definite"),
        (("platform", "inertia"), [0, 0, 0], "platform.inertia: a 3R3T platform needs a positive definite inertia"),
        (("platform", "inertia"), [14, 0, 0], "platform.inertia: a 3R3T platform needs a positive definite inertia"),
        (("platform", "inertia"), [0.01, 0.01, 0.5], r"platform.inertia: the largest principal moment exceeds the "
                                                     r"sum of the other two.*0.01, 0.01, 0.5 kg m\^2"),
        (("platform", "mass"), float("nan"), "platform.mass: must be a finite number >= 0"),
        (("platform", "mass"), -2.0, "platform.mass: must be a finite number >= 0"),
        (("winch",), {"drum_radius": 0.0}, "winch.drum_radius: must be a finite number > 0"),
        (("winch",), {"torque": 3.0}, "winch: unknown key 'torque'"),
    ],
)
def test_bad_robot_files_name_the_problem(path, value, message):
    d = mutate(path, value)
    with pytest.raises(cdpr.RobotFileError, match=message) as info:
        load_dict(d)
    assert "\n" not in str(info.value)
    assert str(info.value).startswith("test.yaml: ")


def test_es_per_cable_override_and_zero_length_cable():
    d = rowc_dict()
    d["cables"][5].pop("E", None)
    d["cables"][5]["EA"] = 1234.0
    assert load_dict(d).ES[5] == 1234.0
    d = rowc_dict()
    d["cables"][0]["exit_point"] = [1.6, 0.30, 0.44]  # = p + b_1 at the home pose
    with pytest.raises(cdpr.RobotFileError, match=r"cables\[0\]: zero length at the home pose"):
        load_dict(d)


def test_fewer_cables_than_dof_but_shared_points_are_fine():
    d = rowc_dict()
    d["cables"] = d["cables"][:5]
    with pytest.raises(cdpr.RobotFileError, match="5 cables cannot control the 6 degrees of freedom"):
        load_dict(d)
    d = rowc_dict()
    d["cables"][1]["exit_point"] = list(d["cables"][0]["exit_point"])  # two cables through one exit point
    assert load_dict(d).n_cables == 8


def test_file_level_errors(tmp_path):
    with pytest.raises(cdpr.RobotFileError, match="unknown robot 'nope'"):
        cdpr.load_robot("nope")
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed\n")
    with pytest.raises(cdpr.RobotFileError, match="bad.yaml: not valid YAML at line"):
        read_robot_file(bad)
    with pytest.raises(cdpr.RobotFileError, match="cannot read the robot file"):
        read_robot_file(tmp_path / "missing.yaml")
    bad.write_text("- just\n- a list\n")
    with pytest.raises(cdpr.RobotFileError, match="top level: expected a mapping"):
        read_robot_file(bad)


def test_a_key_given_twice_is_an_error_at_its_second_line(tmp_path):
    # PyYAML keeps the last of two equal keys silently; a robot file naming its robot twice, or a
    # cable its exit point twice, is a mistake. Keys merged in with "<<" may be overridden.
    text = (MODELS_DIR / "rowc.yaml").read_text()
    path = tmp_path / "twice.yaml"
    for old, new, message in [
        ("name: rowc", "name: rowc\nname: other", "at line 2: key 'name' given twice (first at line 1)"),
        ("{exit_point: [3.0, 0.14, 1.5],", "{exit_point: [3.0, 0.14, 1.5], exit_point: [3.0, 0.1, 1.0],",
         "key 'exit_point' given twice"),
        ("  t_min: 10.0", "  t_min: 10.0\n  t_min: 12.0", "key 't_min' given twice"),
    ]:
        path.write_text(text.replace(old, new, 1))
        with pytest.raises(cdpr.RobotFileError, match=re.escape(f"twice.yaml: not valid YAML {message}"
                                                                if message.startswith("at") else message)):
            read_robot_file(path)
    path.write_text(text.replace("{exit_point: [3.0, 0.14, 1.5],",
                                 "{<<: {t_min: 5.0, t_max: 100.0}, t_min: 6.0, exit_point: [3.0, 0.14, 1.5],", 1))
    robot = cdpr.load_robot(path)
    assert (robot.t_min[0], robot.t_max[0], robot.t_min[1]) == (6.0, 100.0, 10.0)


def test_planar_files_accept_xz_points_and_reject_off_plane_points():
    planar = cdpr.load_robot("planar5")
    assert np.all(planar.exit_points[:, 1] == 0.0)
    d = yaml.safe_load((MODELS_DIR / "planar5.yaml").read_text())
    d["cables"][0]["exit_point"] = [0.0, 0.1, 1.5]
    with pytest.raises(cdpr.RobotFileError, match="every point must have y = 0"):
        load_dict(d)
    d = yaml.safe_load((MODELS_DIR / "planar5.yaml").read_text())
    d["platform"]["com"] = [0.0, 0.01, 0.0]
    with pytest.raises(cdpr.RobotFileError, match="centre of mass must have y = 0"):
        load_dict(d)


def test_from_arrays_validates(rng):
    a = rng.uniform(0, 1, (8, 3))
    b = rng.uniform(-0.1, 0.1, (8, 3))
    kw = dict(t_min=1.0, t_max=2.0, ES=1e4, mass=1.0, inertia=[0.01, 0.01, 0.01])
    r = cdpr.Robot.from_arrays(a, b, t_min=1.0, t_max=np.full(8, 50.0), ES=1e4, mass=1.0, inertia=np.eye(3) * 0.01,
                               home_pose=[0.5, 0.5, 0.5, 0, 0, 0])
    assert r.n_cables == 8 and np.all(r.t_max == 50.0)
    with pytest.raises(ValueError, match=r"t_max: expected a scalar or 8 values"):
        cdpr.Robot.from_arrays(a, b, **{**kw, "t_max": np.ones(3)})
    with pytest.raises(ValueError, match=r"exit_points: expected an \(m, 3\) array"):
        cdpr.Robot.from_arrays(a[:, :2], b, **kw)
    with pytest.raises(ValueError, match="anchor_points: expected shape"):
        cdpr.Robot.from_arrays(a, b[:4], **kw)
    with pytest.raises(ValueError, match=r"cables\[\d\].exit_point: not a finite number"):
        cdpr.Robot.from_arrays(np.where(a > 0.9, np.inf, a), b, **kw)
    with pytest.raises(ValueError, match=r"cables\[0\]: E S must be > 0"):
        cdpr.Robot.from_arrays(a, b, **{**kw, "ES": 0.0})
    with pytest.raises(ValueError, match="motion_pattern: expected one of"):
        cdpr.Robot.from_arrays(a, b, **kw, motion_pattern="6R")


def test_from_arrays_follows_the_file_rules(rng):
    # The same description by file and by arrays: the same robot, and the same errors (one validator).
    d = rowc_dict()
    rowc = load_dict(d)
    same = cdpr.Robot.from_arrays(rowc.exit_points, rowc.anchor_points, t_min=rowc.t_min, t_max=rowc.t_max, ES=rowc.ES,
                                  mass=rowc.mass, inertia=np.diag(rowc.inertia), home_pose=rowc.home_pose)
    np.testing.assert_array_equal(same.inertia, rowc.inertia)  # 3 diagonal values, as files allow
    np.testing.assert_array_equal(same.wrench_matrix(same.home_pose), rowc.wrench_matrix(rowc.home_pose))
    assert same.winch == cdpr.WinchParameters()  # the documented default, as for a file without a winch
    base = dict(t_min=rowc.t_min, t_max=rowc.t_max, ES=rowc.ES, home_pose=rowc.home_pose)
    with pytest.raises(TypeError, match="mass"):  # required, as in a file
        cdpr.Robot.from_arrays(rowc.exit_points, rowc.anchor_points, inertia=np.diag(rowc.inertia), **base)
    with pytest.raises(ValueError, match="platform.inertia: required for motion pattern 3R3T"):
        cdpr.Robot.from_arrays(rowc.exit_points, rowc.anchor_points, mass=3.0, **base)
    for bad in (float("nan"), -1.0):
        messages = []
        for build in (lambda: load_dict(mutate(("platform", "mass"), bad)),
                      lambda: cdpr.Robot.from_arrays(rowc.exit_points, rowc.anchor_points, mass=bad,
                                                     inertia=np.diag(rowc.inertia), **base)):
            with pytest.raises(ValueError) as info:
                build()
            messages.append(str(info.value).split(": ", 1)[1])  # without the origin (file or from_arrays)
        assert messages[0] == messages[1] and messages[0].startswith("platform.mass:")
    # Point masses need no inertia, by file and by arrays.
    point = cdpr.load_robot("point5")
    cdpr.Robot.from_arrays(point.exit_points, None, t_min=point.t_min, t_max=point.t_max, ES=point.ES, mass=point.mass,
                           motion_pattern="3T", home_pose=point.home_pose)


def test_winch_section_and_replace():
    d = rowc_dict()
    d["winch"] = {"torque_limit": 10.0, "drum_radius": 0.05}
    robot = load_dict(d)
    assert robot.winch.torque_limit == 10.0 and robot.winch.gear_ratio == cdpr.WinchParameters().gear_ratio
    assert robot.winch.max_tension == pytest.approx(5.0 * 10.0 / 0.05)
    stronger = robot.replace(t_max=400.0)
    assert np.all(stronger.t_max == 400.0) and stronger.winch == robot.winch and stronger.name == robot.name
    with pytest.raises(ValueError, match="replace: unknown field"):
        robot.replace(colour="red")


def test_inertia_of_rigid_bodies_passes_and_impossible_ones_are_named():
    """A rigid body's principal moments obey A + B >= C (each is a sum of m (x^2 + y^2) over the
    body, and x^2 + y^2 <= (y^2 + z^2) + (x^2 + z^2)); a thin plate meets it with equality. Random
    point clouds give inertias that pass, turned inertias are judged by their principal moments,
    and a 1R2T platform only needs Iyy > 0; from_arrays and robot.replace check the same."""
    rng = np.random.default_rng(5)
    rowc = cdpr.load_robot("rowc")
    for _ in range(20):
        points, masses = rng.normal(size=(12, 3)) * rng.uniform(0.01, 0.5, 3), rng.uniform(0.1, 1.0, 12)
        if rng.uniform() < 0.3:
            points[:, 2] = 0.0  # a plate: A + B = C
        inertia = sum(m * (p @ p * np.eye(3) - np.outer(p, p)) for m, p in zip(masses, points))
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        rowc.replace(inertia=q @ inertia @ q.T)  # accepted
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    with pytest.raises(ValueError, match="triangle inequality"):
        rowc.replace(inertia=q @ np.diag([0.01, 0.01, 0.5]) @ q.T)
    planar = cdpr.load_robot("planar5")
    planar.replace(inertia=[0.0, 0.01, 0.0])  # only the moment about y matters in the plane
    with pytest.raises(ValueError, match="a 1R2T platform turns about y: its moment Iyy must be > 0"):
        planar.replace(inertia=[0.01, 0.0, 0.01])
    cdpr.load_robot("point5").replace(inertia=np.zeros(3))  # a point mass does not turn
