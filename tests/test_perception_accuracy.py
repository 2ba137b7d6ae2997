"""Perception accuracy at fixed poses in the real simulator (stored frames, no rendering).

The fixtures (tests/fixtures/perception/accuracy, from make_accuracy_frames.py) hold the hard
cases: posts split across two cameras, cut by the blind spot or the top border, the lower part
hidden by near walls; openings at 45/135 degrees (the radial maze, a T junction seen
diagonally). Truth is the simulator's: post bearings and distances from the geometry, their
visibility by mj_ray, openings from the maze's links with mj_ray clearances; never the
detectors' own rules. One render test re-renders every place live.

Tolerances sit just above what the detectors achieve (measured on these fixtures and on 120
random poses in the T and radial mazes, bench-style): bearing |error| max 0.35 deg here (0.42
at random poses), mean 0.10, signed mean -0.018; distance max 2.2% with the rim in view,
6.8% for a post over the top border (width cue only); openings exact, clearances within 0.1 mm.
"""

from __future__ import annotations

import functools
import os

import numpy as np
import pytest

from fixtures.perception.accuracy.places import BLIND_EDGE_DEG, MAZES, PLACES
from fixtures.perception.frame_store import check_identities, load_frames, read_truth
from perception.compass import axis_offset, snapped_heading, wrap_deg
from perception.percept import Percept
from perception.pipeline import perceive
from tamwg_mj.config.robot import RobotConfig
from tamwg_mj.sim.cameras import camera_infos
from tamwg_mj.worlds.physics import scene_spec

ACC = os.path.join(os.path.dirname(__file__), "fixtures", "perception", "accuracy")
TRUTH: dict[str, dict] = read_truth(ACC)
CAMS = camera_infos(RobotConfig())
SCENES = {key: scene_spec(maze, RobotConfig()) for key, maze in MAZES.items()}
BEARING_TOL_DEG = 0.5          # any one sighting (a 1-degree bias breaks it)
BEARING_BIAS_TOL_DEG = 0.1     # signed mean over all sightings
BEARING_MEAN_TOL_DEG = 0.15    # mean |error| over all sightings
DISTANCE_TOL_REL = 0.035       # the top rim in view (rim and width cues)
DISTANCE_TOL_REL_NO_RIM = 0.08  # the rim above the image: the width cue alone
IDENTITY_TOL_DEG = 10.0        # a sighting further off than this is a false one
CLEARANCE_TOL_M = 0.002        # measured within 0.1 mm; truth rounded to 0.1 mm
OPENING_PLACES = sorted(n for n, t in TRUTH.items() if t["case"] == "openings")
# Known clearance bugs (place -> what is wrong), strict xfails: a fix makes them fail here.
# None now: r_centre_misaligned and r_arm_se_across read short from a wall through two points
# on different walls run on at an occlusion edge (perception/walls.py now runs on only walls
# seen at three points).
CLEARANCE_BUGS: dict[str, str] = {}


def percept_of(frames: dict[str, np.ndarray], truth: dict) -> Percept:
    """As the runner perceives: the axis offset and wall directions from (exact) odometry."""
    scene, heading = SCENES[truth["maze"]], truth["pose"][2]
    return perceive(frames, CAMS, np.array(truth["ranges"]), np.array(truth["range_angles_deg"]),
                    scene, axis_offset_deg=axis_offset(heading),
                    wall_dirs_deg=scene.wall_dirs_in_frame(snapped_heading(heading)))


@functools.cache
def percept_at(place: str) -> Percept:
    return percept_of(load_frames(ACC, place, CAMS), TRUTH[place])


def expected_posts(truth: dict) -> dict[str, dict]:
    """The posts that must be reported: visible ones, and the one a blind-spot case cuts."""
    return {c: t for c, t in truth["posts"].items()
            if t["visible"] or (truth["case"] == "blind_edge" and c == truth["post"])}


def errors(truth: dict, p: Percept) -> dict[str, tuple[float, float] | None]:
    """Per expected post: (signed bearing error deg, relative distance error), None if missed."""
    out = {}
    for colour, t in expected_posts(truth).items():
        seen = p.landmark(colour)
        out[colour] = None if seen is None else (
            wrap_deg(seen.bearing_deg - t["bearing_deg"]),
            (seen.distance_m - t["distance_m"]) / t["distance_m"])
    return out


def check_posts(place: str, truth: dict, p: Percept) -> None:
    for colour, err in errors(truth, p).items():
        assert err is not None, f"{place}: {colour} post missed"
        bearing, dist = err
        tol = DISTANCE_TOL_REL_NO_RIM if truth["posts"][colour]["top_cut"] else DISTANCE_TOL_REL
        assert abs(bearing) <= BEARING_TOL_DEG, f"{place}: {colour} bearing off {bearing:+.3f}"
        assert abs(dist) <= tol, f"{place}: {colour} distance off {dist:+.2%}"


@pytest.mark.parametrize("place", sorted(TRUTH))
def test_posts_found_at_their_bearing_and_distance(place):
    check_posts(place, TRUTH[place], percept_at(place))


def test_no_bearing_bias_over_all_sightings():
    errs = [e[0] for place in TRUTH for e in errors(TRUTH[place], percept_at(place)).values()
            if e is not None]
    assert len(errs) >= 50
    assert abs(float(np.mean(errs))) <= BEARING_BIAS_TOL_DEG
    assert float(np.mean(np.abs(errs))) <= BEARING_MEAN_TOL_DEG


@pytest.mark.parametrize("place", sorted(TRUTH))
def test_no_false_or_double_sightings(place):
    check_identities(place, TRUTH[place]["posts"], percept_at(place).landmarks, IDENTITY_TOL_DEG)


@pytest.mark.parametrize("place", sorted(TRUTH))
def test_each_place_holds_its_case(place):
    # The fixture must show what it claims, by the simulator's truth (not the detector's).
    t = TRUTH[place]
    post = t["posts"].get(t["post"]) if t["post"] else None
    if t["case"] == "seam":
        assert len(post["cameras"]) == 2 and post["visible"]
    elif t["case"] == "blind_edge":
        assert post["unobstructed"] and not post["in_field"]
        assert abs(post["bearing_deg"]) - post["half_width_deg"] < BLIND_EDGE_DEG
    elif t["case"] == "top_cut":
        assert post["top_cut"] and post["visible"]
    elif t["case"] == "hidden":
        # Every post past a wall loses its foot (walls stand above the cameras); these lose
        # a third: ray_fraction of the others here is 0.8 to 0.88.
        assert post["visible"] and post["ray_fraction"] <= 0.7
    else:
        assert t["case"] == "openings"
        assert any(turn % 90 for turn in t["openings_deg"]) or t["maze"] == "radial"


@pytest.mark.parametrize("place", OPENING_PLACES)
def test_openings_exact(place):
    assert list(percept_at(place).openings_deg) == TRUTH[place]["openings_deg"]


@pytest.mark.parametrize("place", [
    pytest.param(n, marks=pytest.mark.xfail(strict=True, reason=CLEARANCE_BUGS[n]))
    if n in CLEARANCE_BUGS else n for n in OPENING_PLACES])
def test_opening_clearances(place):
    p, t = percept_at(place), TRUTH[place]
    assert list(p.openings_deg) == t["openings_deg"]
    assert np.allclose(p.opening_clearance_m, t["opening_clearance_m"], rtol=0.0,
                       atol=CLEARANCE_TOL_M), place


def test_truth_is_of_these_places():
    # places.py edited without re-running make_accuracy_frames.py
    assert {n: PLACES[n].pose for n in PLACES} == {n: tuple(t["pose"]) for n, t in TRUTH.items()}


def test_fixtures_are_small():
    total = sum(os.path.getsize(os.path.join(ACC, f)) for f in os.listdir(ACC))
    assert total < 300_000


@pytest.mark.render
def test_live_renders_meet_the_same_tolerances():
    # Asset or renderer drift: the simulator's truth and the detectors' accuracy, now.
    from fixtures.perception.accuracy.make_accuracy_frames import render_all

    frames, truth = render_all()
    assert sorted(truth) == sorted(TRUTH)
    for place, live in truth.items():
        stored = TRUTH[place]
        for colour, t in live["posts"].items():
            assert t["bearing_deg"] == pytest.approx(stored["posts"][colour]["bearing_deg"],
                                                     abs=1e-3)
            assert t["visible"] == stored["posts"][colour]["visible"], (place, colour)
        assert live.get("openings_deg") == stored.get("openings_deg")
        p = percept_of(frames[place], live)
        check_posts(place, live, p)
        if live["case"] == "openings":
            assert list(p.openings_deg) == live["openings_deg"], place
