"""cdpr.io: CASPR's and WireX's robot files read into robots, checked against the shipped models
and hand-computed values; save_yaml round-trips every shipped model; each rejection names the
element. The data is in tests/data/caspr and tests/data/wirex (with their licences)."""

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import cdpr
from cdpr.io import CASPR_IDEAL_ES, load_caspr, load_wirex, save_yaml
from cdpr.model.robot_file import RobotFileError

DATA = Path(__file__).resolve().parent / "data"
CASPR = DATA / "caspr"
WIREX = DATA / "wirex"


def caspr_cogiro(**kw) -> cdpr.Robot:
    return load_caspr(CASPR / "CoGiRo_bodies.xml", CASPR / "CoGiRo_cables.xml", **kw)


def quiet(fn, *args, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cdpr.RobotWarning)
        return fn(*args, **kw)


# --- CASPR ------------------------------------------------------------------------------------
def test_caspr_cogiro_is_the_shipped_cogiro():
    """cogiro.yaml took geometry, limits, mass, centre of mass and inertia from these files
    (its source says so) and ASSUMED E S and the winch: the first compare exactly, E S is the
    importer's documented assumption (the same as cogiro's), the winch is given."""
    shipped = cdpr.load_robot("cogiro")
    robot = caspr_cogiro(winch=shipped.winch)
    for field in ("exit_points", "anchor_points", "t_min", "t_max", "com", "inertia", "home_pose", "gravity"):
        np.testing.assert_array_equal(getattr(robot, field), getattr(shipped, field), err_msg=field)
    assert robot.mass == shipped.mass and robot.motion_pattern == shipped.motion_pattern
    assert robot.winch == shipped.winch and robot.name == "cogiro"
    np.testing.assert_allclose(robot.ES, shipped.ES, rtol=1e-15)  # 100 GPa x 12.57 mm^2 both
    assert "ASSUMED" in robot.source and "CoGiRo_cables.xml" in robot.source
    # Without a winch: the motors give exactly the largest force_max (5000 N), no warning.
    with warnings.catch_warnings():
        warnings.simplefilter("error", cdpr.RobotWarning)
        default = caspr_cogiro()
    assert default.winch.max_tension == pytest.approx(5000.0, rel=1e-12)


def test_caspr_planar_springs_com_reference_and_inertia_at_the_joint():
    robot = quiet(load_caspr, CASPR / "small_planar_bodies.xml", CASPR / "small_planar_cables.xml", ES=5e4)  # a parsing test
    assert robot.motion_pattern == "1R2T" and robot.name == "planar" and robot.cable_names == ("c1", "c2", "c3", "c4")
    np.testing.assert_array_equal(robot.home_pose, [0.5, 0.4, 0.1])
    np.testing.assert_array_equal(robot.ES, [20000, 30000, 5e4, 5e4])  # K of the springs, ES of the ideal ones
    np.testing.assert_array_equal(robot.t_min, 5.0)
    # c1 is attached relative to the centre of mass (0, 0, 0.1): b = (-0.1, 0, 0.1)
    np.testing.assert_allclose(robot.anchor_points[0], [-0.1, 0.0, 0.1])
    # c2 lists the platform first: the base point is still the link-0 one
    np.testing.assert_array_equal(robot.exit_points[1], [1, 0, 1])
    # inertia at the joint -> at the centre of mass: I - m (|c|^2 E - c c^T), c = (0, 0, 0.1), m = 2
    np.testing.assert_allclose(np.diag(robot.inertia), [0.05 - 0.02, 0.06 - 0.02, 0.03], atol=1e-15)


def test_caspr_euler_xyz_home_pose_is_converted():
    """CASPR's R = Rx(a) Ry(b) Rz(g); the pose's R = Rz(psi) Ry(theta) Rx(phi): same matrix."""
    text = (CASPR / "CoGiRo_bodies.xml").read_text().replace('q_initial="0 0 2.0 0 0 0"', 'q_initial="0.1 0 2.0 0.2 -0.3 0.4"')
    path = Path(pytest.importorskip("tempfile").mkdtemp()) / "b.xml"
    path.write_text(text)
    robot = quiet(load_caspr, path, CASPR / "CoGiRo_cables.xml")
    a, b, g = 0.2, -0.3, 0.4
    rx = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    ry = np.array([[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]])
    rz = np.array([[math.cos(g), -math.sin(g), 0], [math.sin(g), math.cos(g), 0], [0, 0, 1]])
    np.testing.assert_allclose(cdpr.rotation_matrix(robot.home_pose), rx @ ry @ rz, atol=1e-12)
    np.testing.assert_allclose(robot.home_pose[:3], [0.1, 0, 2.0])


def test_caspr_base_rotating_pulley_is_the_cables_pulley():
    """CASPR's <base_rotating_pulley> (the point where the cable enters, its radius, the direction
    it enters along) is cdpr's exit point, pulley radius and swivel axis: the robot equals the
    same cable set with point exits given that pulley."""
    # the small planar robot cannot hold itself at its home pose (a RobotWarning), nor over the pulley
    springs = quiet(load_caspr, CASPR / "small_planar_bodies.xml", CASPR / "small_planar_cables.xml", "springs")
    rotating = quiet(load_caspr, CASPR / "small_planar_bodies.xml", CASPR / "small_planar_cables.xml", "rotating")
    np.testing.assert_array_equal(rotating.exit_points, springs.exit_points)
    assert rotating.pulley_radius.tolist() == [0.05, 0.0, 0.0, 0.0]
    np.testing.assert_array_equal(rotating.pulley_axis[0], [0.0, 0.0, 1.0])  # (0 0 2), normalised
    by_hand = quiet(springs.replace, pulley_radius=[0.05, 0, 0, 0], pulley_axis=[[0, 0, 1]] + [[0, 0, 0]] * 3)
    q = rotating.home_pose
    np.testing.assert_array_equal(rotating.cable_lengths(q), by_hand.cable_lengths(q))
    assert rotating.cable_lengths(q)[0] != springs.cable_lengths(q)[0]


def test_caspr_point_mass_folds_the_anchor_into_the_exit_point():
    robot = load_caspr(CASPR / "small_point_bodies.xml", CASPR / "small_point_cables.xml")
    assert robot.motion_pattern == "3T"
    np.testing.assert_allclose(robot.home_pose, [0.5, 0.5, 0.5])  # q_initial + the joint frame's location
    np.testing.assert_allclose(robot.exit_points[0], [-0.05, 0, 1])
    np.testing.assert_array_equal(robot.ES, CASPR_IDEAL_ES)
    # the cable from a_1 to p + b_1 has the folded cable's length
    p = robot.home_pose
    assert robot.cable_lengths(p)[0] == pytest.approx(np.linalg.norm([0, 0, 1] - (p + [0.05, 0, 0])), rel=1e-14)


@pytest.mark.parametrize("cable_set, match", [
    ("pulley", r"<cable_ideal name=\"routed\">: <attachments>: exactly two <attachment>"),
    ("vsd", r"<cable_vsd_torsion_spring name=\"v\"> .*cable type not supported"),
    ("no_max", r"<cable_ideal name=\"nomax\">: <properties>: expected one <force_max>, found 0"),
    ("missing", r"<cable_set id='missing'> not found \(present: springs, rotating, pulley, vsd, no_max\)"),
])
def test_caspr_rejections_name_the_element(cable_set, match):
    with pytest.raises(RobotFileError, match=match):
        load_caspr(CASPR / "small_planar_bodies.xml", CASPR / "small_planar_cables.xml", cable_set)


def test_caspr_rejects_several_links_and_unknown_joints(tmp_path):
    with pytest.raises(RobotFileError, match=r"small_two_links_bodies.xml: <links>: only one <link_rigid>"):
        load_caspr(CASPR / "small_two_links_bodies.xml", CASPR / "CoGiRo_cables.xml")
    bodies = (CASPR / "CoGiRo_bodies.xml").read_text()
    (tmp_path / "b.xml").write_text(bodies.replace("SPATIAL_EULER_XYZ", "S_EULER_XYZ"))
    with pytest.raises(RobotFileError, match=r"<link_rigid name=\"CoGiRo\">: <joint type='S_EULER_XYZ'> is not supported"):
        load_caspr(tmp_path / "b.xml", CASPR / "CoGiRo_cables.xml")
    (tmp_path / "b.xml").write_text(bodies.replace("<mass>91.058</mass>", ""))
    with pytest.raises(RobotFileError, match=r"<physical>: expected one <mass>, found 0"):
        load_caspr(tmp_path / "b.xml", CASPR / "CoGiRo_cables.xml")
    (tmp_path / "b.xml").write_text(bodies.replace("<Ixx>36.598</Ixx>", "<Ixx>heavy</Ixx>"))
    with pytest.raises(RobotFileError, match=r"<inertia>: <Ixx>: expected a number, got 'heavy'"):
        load_caspr(tmp_path / "b.xml", CASPR / "CoGiRo_cables.xml")
    (tmp_path / "b.xml").write_text("<bodies_system><links>")
    with pytest.raises(RobotFileError, match=r"b.xml: not valid XML"):
        load_caspr(tmp_path / "b.xml", CASPR / "CoGiRo_cables.xml")


# --- WireX ------------------------------------------------------------------------------------
def wirex_cogiro() -> cdpr.Robot:
    return load_wirex(WIREX / "CoGiRo.wcrfx", home_pose=[0, 0, 2, 0, 0, 0])


def test_wirex_cogiro_agrees_with_the_shipped_cogiro_where_both_describe_it():
    """Both describe CoGiRo's geometry (docs/import.md lists the differences): WireX's points
    (from Berti, Merlet, Caricato 2014) are within 0.27 m of CASPR's exit points (per coordinate) and 1 mm of its
    anchor points. The platform, tension limits and stiffness differ (WireX's placeholder
    platform, its IPAnema winch)."""
    shipped = cdpr.load_robot("cogiro")
    robot = quiet(wirex_cogiro)
    assert robot.n_cables == shipped.n_cables == 8 and robot.motion_pattern == "3R3T"
    d_exit = np.abs(robot.exit_points - shipped.exit_points).max()
    d_anchor = np.abs(robot.anchor_points - shipped.anchor_points).max()
    assert d_exit < 0.27 and d_anchor < 0.001, (d_exit, d_anchor)
    # the same frame: exit points spread over 14.6 x 10.6 m (WireX) and 15.0 x 11.0 m (CASPR), anchors on a 1 m platform
    np.testing.assert_allclose(np.ptp(robot.exit_points, axis=0), np.ptp(shipped.exit_points, axis=0), atol=0.4)
    np.testing.assert_allclose(robot.cable_lengths(shipped.home_pose), shipped.cable_lengths(shipped.home_pose),
                               atol=0.2)
    # what differs (listed in docs/import.md)
    assert robot.t_max[0] == 720.0 and shipped.t_max[0] == 5000.0
    assert robot.mass == 25.0 and shipped.mass == 91.058


def test_wirex_ipanema_fields_by_hand():
    robot = quiet(load_wirex, WIREX / "IPAnema.wcrfx")
    assert robot.name == "ipanema" and robot.n_cables == 8
    np.testing.assert_array_equal(robot.exit_points[4], [-2.0, 1.5, 0.0])
    np.testing.assert_array_equal(robot.anchor_points[1], [0.06, 0.06, 0.0])
    np.testing.assert_array_equal(robot.home_pose, [0, 0, 1, 0, 0, 0])  # the centroid of the exit points
    np.testing.assert_allclose(robot.ES, 110e9 * math.pi * 0.006 ** 2, rtol=1e-15)
    np.testing.assert_array_equal(robot.t_max, 720.0)
    np.testing.assert_array_equal(robot.t_min, 0.0)
    # WireX's placeholder platform (a lone Ixx = 14, centre of gravity 1 m off a 0.12 m platform):
    # the inertia of a uniform 25 kg box on the anchors (0.12 x 0.12 m, a tenth as thick) and P
    assert robot.mass == 25.0
    np.testing.assert_allclose(np.diag(robot.inertia), 25.0 / 12 * np.array([0.12**2 + 0.012**2, 0.12**2 + 0.012**2,
                                                                            2 * 0.12**2]), rtol=1e-12)
    np.testing.assert_array_equal(robot.com, 0.0)
    assert "ASSUMED" in robot.source and "diag(14, 0, 0)" in robot.source
    w = robot.winch
    assert (w.drum_radius, w.gear_ratio, w.rotor_inertia) == (0.1, 3.0, 0.001527)
    assert w.speed_limit == pytest.approx(6000 * 2 * math.pi / 60, rel=1e-15)
    assert w.max_tension == pytest.approx(720.0, rel=1e-12)  # G torque_limit / r = f_max
    assert w.drum_inertia == cdpr.WinchParameters().drum_inertia  # not in WireX: the default


def test_shipped_ipanema_is_the_wirex_file():
    """ipanema.yaml holds what load_wirex makes of IPAnema.wcrfx, the placeholder platform's
    centre of mass and inertia included (its source names them as ASSUMED), and loading the file
    says what it assumed."""
    shipped = cdpr.load_robot("ipanema")
    with pytest.warns(cdpr.RobotWarning, match=r"IPAnema.wcrfx: ASSUMED the inertia of a uniform box "
                                                   r"spanning the anchor points, diag\(0.0303, 0.0303, 0.06\) kg m\^2, in place "
                                                   r"of the file's diag\(14, 0, 0\)"):
        robot = load_wirex(WIREX / "IPAnema.wcrfx")
    for field in ("exit_points", "anchor_points", "t_min", "t_max", "ES", "l_extra", "home_pose", "gravity", "com",
                  "inertia"):
        np.testing.assert_array_equal(getattr(robot, field), getattr(shipped, field), err_msg=field)
    # the file's pulleys (100 mm, swivel axes along the base frames' z) are read; the shipped
    # model leaves them out
    np.testing.assert_array_equal(robot.pulley_radius, 0.1)
    np.testing.assert_array_equal(robot.pulley_axis, np.tile([0.0, 0.0, 1.0], (8, 1)))
    assert not shipped.has_pulleys
    assert robot.winch == shipped.winch and robot.mass == shipped.mass
    assert "WireX" in shipped.source and "MIT" in shipped.source and "ASSUMED" in shipped.source


def test_wirex_files_without_their_winch_or_cable_load_with_defaults():
    """Two of WireX's own files name a winch they do not define, and carry no <cable>: they load
    as WireX loads them, with defaults, and a RobotWarning names what was assumed. Segesta takes
    its tension limits from its <application> (40 to 1000 N) and the default winch with the motor
    torque that gives 1000 N; 2DIPAnema2 then is refused for what it is, a 3R3T robot of 4 cables."""
    with pytest.warns(cdpr.RobotWarning, match=r"Segesta.wcrfx: ASSUMED the project's default winch .* for the "
                                                   r"winch 'SEGESTA-Winde'"):
        segesta = load_wirex(WIREX / "Segesta.wcrfx")
    default = cdpr.WinchParameters()
    assert segesta.n_cables == 8 and segesta.motion_pattern == "3R3T"
    np.testing.assert_array_equal(segesta.t_min, 40.0)
    np.testing.assert_array_equal(segesta.t_max, 1000.0)
    np.testing.assert_array_equal(segesta.ES, 6e4)
    assert segesta.winch.drum_radius == default.drum_radius and segesta.winch.gear_ratio == default.gear_ratio
    assert segesta.winch.max_tension == pytest.approx(1000.0, rel=1e-12)
    assert cdpr._core.inertia_error("3R3T", segesta.inertia) is None
    for what in ("E S = 60000 N", "t_max = 1000 N", "the file's diag(14, 0, 0)", "the centre of gravity at P in place of the file's (0, 1, 0.2) m"):
        assert what in segesta.source, what
    with pytest.warns(cdpr.RobotWarning, match="SEGESTA-winde"), \
            pytest.raises(RobotFileError, match="4 cables cannot control the 6 degrees of freedom"):
        load_wirex(WIREX / "2DIPAnema2.wcrfx")


def test_wirex_pulley_axes_are_the_base_frames_z_axes(tmp_path):
    """A <base> turned so that its z axis is (0, 0.6, 0.8): the pulley's swivel axis; a base
    without a radius is a point exit; a cable over WireX's pulley has the length WireX's model
    gives it, r beta + l_f with beta = acos(l_f / |BM|) + acos(b_z / |BM|) in the base frame
    (Kinematics.cpp, doInverseKinematicsPulleyEx), evaluated here by that formula."""
    text = (WIREX / "IPAnema.wcrfx").read_text()
    old = '<base x="-2.000000" y="1.500000" z="2.000000" a11="1.000000" a21="0.000000" a31="0.000000" ' \
          'a12="0.000000" a22="1.000000" a32="0.000000" a13="0.000000" a23="0.000000" a33="1.000000" radius="0.100000" />'
    assert old in text
    new = old.replace('a12="0.000000" a22="1.000000" a32="0.000000" a13="0.000000" a23="0.000000" a33="1.000000"',
                      'a12="0.000000" a22="0.800000" a32="-0.600000" a13="0.000000" a23="0.600000" a33="0.800000"')
    path = tmp_path / "turned.wcrfx"
    path.write_text(text.replace(old, new, 1))
    robot = quiet(load_wirex, path)
    i = int(np.argmax(np.all(robot.exit_points == [-2.0, 1.5, 2.0], axis=1)))
    np.testing.assert_allclose(robot.pulley_axis[i], [0.0, 0.6, 0.8], atol=1e-15)
    R = np.array([[1, 0, 0], [0, 0.8, 0.6], [0, -0.6, 0.8]])  # the base frame, columns a_1j, a_2j, a_3j
    q = robot.home_pose
    B = q[:3] + robot.anchor_points[i]
    b = R.T @ (B - robot.exit_points[i])
    r = robot.pulley_radius[i]
    bxy, bz = np.hypot(b[0], b[1]), b[2]
    BM = np.hypot(bxy - r, bz)
    lf = np.sqrt(bz ** 2 + (bxy - r) ** 2 - r ** 2)
    beta = np.arccos(lf / BM) + np.arccos(bz / BM)
    assert abs(robot.cable_lengths(q)[i] - (r * beta + lf)) < 1e-12
    assert abs(robot.pulley_angles(q)[1][i] - beta) < 1e-12


def test_wirex_planar_point_mass():
    robot = load_wirex(WIREX / "small_planar.wcrfx")
    assert not robot.has_pulleys  # a planar robot's pulley axes (WireX's z) leave its plane
    assert robot.motion_pattern == "2T" and robot.name == "small_planar"
    # WireX's (x, y) plane is the project's (x, z) plane; chain 3's platform offset is folded in
    np.testing.assert_array_equal(robot.exit_points, [[0, 0, 1], [1, 0, 1], [0.9, 0, 0], [0, 0, 0]])
    np.testing.assert_allclose(robot.home_pose, [0.475, 0.5])
    np.testing.assert_array_equal(robot.t_min, 2.0)
    np.testing.assert_allclose(robot.ES, 1e11 * math.pi * 1e-6, rtol=1e-15)
    assert robot.winch.max_tension == pytest.approx(100.0, rel=1e-12)
    assert robot.winch.speed_limit == pytest.approx(100 * math.pi, rel=1e-15)


@pytest.mark.parametrize("old, new, match", [
    ('motionpattern="2T"', 'motionpattern="2R3T"', r"<robot name=\"Small Planar\">: attribute 'motionpattern' = '2R3T'"),
    ('<controller ipo_clock="4.0" />', "<camera />", r"<camera> is not supported"),
    ('<chain id="4" winchtype="W">', '<chain id="4" winchtype="V">', r"<chain> winchtype: every chain must use the same"),
    ('<cable name="c"', '<winch name="W"><cable f_max="1"/><motor gear_ratio="1" inertia="0" angular_velocity="1"/><drum r_drum="1"/></winch><cable name="c"',
     r"<winch name='W'> \(the chains' winchtype\): expected one, found 2"),
    ('f_max="100.0"', "", r"<winch name=\"W\">: <cable>: attribute 'f_max' is missing"),
    ('mass="2.0"', 'mass="two"', r"<platform name=\"p\"> attribute 'mass': expected a number, got 'two'"),
    ('dfriction="0"', 'dfriction="0.3"', r"<drum> attribute 'dfriction': only 0 is supported"),
    ('<base x="1" y="0" z="0"', '<base x="1" y="0" z="0.5"', r"<chain id=\"3\">: <base>: a planar robot's points"),
    ('elasticity="100000000000"', "", r"<cable name=\"c\">: attribute 'elasticity' is missing"),
])
def test_wirex_rejections_name_the_element(tmp_path, old, new, match):
    text = (WIREX / "small_planar.wcrfx").read_text()
    assert old in text
    path = tmp_path / "bad.wcrfx"
    path.write_text(text.replace(old, new, 1))
    with pytest.raises(RobotFileError, match=match):
        load_wirex(path)


# --- the project's own format -----------------------------------------------------------------
def assert_same_robot(a: cdpr.Robot, b: cdpr.Robot) -> None:
    for field in ("exit_points", "anchor_points", "t_min", "t_max", "ES", "l_extra", "com", "inertia", "gravity",
                  "home_pose"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field), err_msg=field)
    assert (a.name, a.description, a.source, a.motion_pattern, a.mass, a.winch, a.cable_names) == \
        (b.name, b.description, b.source, b.motion_pattern, b.mass, b.winch, b.cable_names)


@pytest.mark.parametrize("name", cdpr.shipped_models())
def test_save_yaml_round_trips_every_shipped_model(name, tmp_path):
    robot = cdpr.load_robot(name)
    back = cdpr.load_robot(save_yaml(robot, tmp_path / f"{name}.yaml"))
    assert_same_robot(back, robot)


@pytest.mark.filterwarnings("ignore::cdpr.RobotWarning")  # odd robots on purpose: not all hold themselves at home
def test_save_yaml_round_trips_imported_and_odd_robots(tmp_path):
    robots = [quiet(load_caspr, CASPR / "small_planar_bodies.xml", CASPR / "small_planar_cables.xml"),
              load_wirex(WIREX / "small_planar.wcrfx"),
              cdpr.load_robot("rowc").replace(t_max=np.linspace(150, 200, 8), ES=np.arange(1, 9) * 1e4 + 0.1,
                                             inertia=[[0.03, 1e-3, 0], [1e-3, 0.04, 0], [0, 0, 0.02]]),
              cdpr.Robot.from_arrays([[0, 0, 1], [1, 0, 1], [1, 0, 0], [0, 0, 0]], None, t_min=1e-7, t_max=1 / 3,
                                     ES=1e4, mass=1 / 7, motion_pattern="2T", home_pose=[0.5, 0.5],
                                     gravity=[0, 0, -9.80665], cable_names=("a", "b", "c", "d"))]
    for k, robot in enumerate(robots):
        assert_same_robot(cdpr.load_robot(save_yaml(robot, tmp_path / f"r{k}.yaml")), robot)


def test_cdpr_convert_between_formats(tmp_path, capsys):
    """`cdpr convert` reads by extension (or --from) and writes what the Python functions write."""
    import warnings

    from cdpr.cli import main

    data = Path(__file__).resolve().parent / "data"
    out = tmp_path / "cogiro.yaml"
    assert main(["convert", str(data / "caspr" / "CoGiRo_bodies.xml"), str(out), "--cables",
                 str(data / "caspr" / "CoGiRo_cables.xml")]) == 0
    a = cdpr.load_robot(out)
    b = cdpr.io.load_caspr(data / "caspr" / "CoGiRo_bodies.xml", data / "caspr" / "CoGiRo_cables.xml")
    np.testing.assert_array_equal(a.exit_points, b.exit_points)
    np.testing.assert_array_equal(a.t_max, b.t_max)
    out = tmp_path / "ipanema.yaml"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cdpr.RobotWarning)  # WireX's placeholder platform (docs/import.md)
        assert main(["convert", str(data / "wirex" / "IPAnema.wcrfx"), str(out)]) == 0
        np.testing.assert_array_equal(cdpr.load_robot(out).exit_points,
                                      cdpr.io.load_wirex(data / "wirex" / "IPAnema.wcrfx").exit_points)
    assert main(["convert", "planar5", str(tmp_path / "p.yml")]) == 0  # a shipped model round trip
    assert cdpr.load_robot(tmp_path / "p.yml").motion_pattern == "1R2T"
    assert main(["convert", str(data / "caspr" / "CoGiRo_bodies.xml"), str(tmp_path / "x.yaml")]) == 2
    assert "--cables: a CASPR model is two files" in capsys.readouterr().err
