"""pretouch.shape_inference and ``pretouch map``: segmentation, the map with its priors and
the files, on the real Kinect frame and on simulated scenes."""

import json
from pathlib import Path

import numpy as np
import pytest

from pretouch.cli import main
from pretouch.mapping import OccupancyMap
from pretouch.perception import KINECT_BOX_PCD, read_pcd
from pretouch.shape_inference import infer_shape

SCENES = Path(__file__).resolve().parents[2] / "scenes"
FILES = ("segmentation.png", "fig5_2.png", "map.ot", "map.bt", "probabilistic_cloud.csv",
         "summary.json", "summary.md", "manifest.json")


def test_the_real_frame_gets_a_map_whose_priors_add_likely_cells(tmp_path):
    assert main(["map", KINECT_BOX_PCD, "--output", str(tmp_path)]) == 0
    for name in FILES:
        assert (tmp_path / name).stat().st_size > 0, name
    s = json.loads((tmp_path / "summary.json").read_text())
    normal = np.array(s["table"][:3])
    assert abs(np.linalg.norm(normal) - 1) < 1e-6
    # The camera (the PCD's VIEWPOINT, the origin) is on the normal's side, 0.6-0.9 m away.
    assert 0.6 < s["table"][3] < 0.9
    # The priors add cells (behind the box, toward the floor) at probabilities below a hit's.
    assert s["occupied_cells_after"] > 1.2 * s["occupied_cells_before"]
    assert s["mean_p_after"] < s["mean_p_before"] <= 0.7 + 1e-6
    # The .bt file reads back with the occupied cells' count of the map (maximum likelihood).
    m = OccupancyMap.read_binary(str(tmp_path / "map.bt"))
    assert abs(len(m.probabilistic_cloud()) - s["occupied_cells_after"]) <= 0.01 * s["occupied_cells_after"]
    rows = np.loadtxt(tmp_path / "probabilistic_cloud.csv", delimiter=",", skiprows=1)
    assert len(rows) == s["occupied_cells_after"] and np.all(rows[:, 3] > 0.5)


@pytest.mark.parametrize("scene, recall_after", [("juice_bottle.toml", 0.4), ("coffee_press.toml", 0.1)])
def test_the_priors_recover_hidden_volume_of_a_transparent_object(tmp_path, scene, recall_after):
    """A finding, not a fit: the Kinect sees under 5 % of each object's volume (glass gives no
    return, the back is hidden); the priors raise that several times, keeping precision."""
    assert main(["map", str(SCENES / scene), "--output", str(tmp_path)]) == 0
    s = json.loads((tmp_path / "summary.json").read_text())
    before, after = s["coverage_before"], s["coverage_after"]
    assert before["recall"] < 0.06
    assert after["recall"] > recall_after and after["recall"] > 4 * before["recall"]
    assert after["precision"] > 0.35
    assert s["shadow_points"] > 500  # the glass's shadow on the table was found


def test_infer_shape_works_in_the_cameras_own_frame():
    cloud = read_pcd(KINECT_BOX_PCD)
    shape = infer_shape(cloud.points, cloud.sensor_origin)
    assert shape.segmentation.has_table and len(shape.object_points) > 1000
    # Every target point stands on the camera's side of the table plane.
    a, b, c, d = shape.segmentation.table.coefficients
    assert np.all(shape.object_points @ np.array([a, b, c]) + d > -0.01)
    assert set(shape.seconds) >= {"segmentation", "shadows", "scan", "occlusion", "transparency"}


def test_a_cloud_without_objects_is_a_named_error():
    xs, ys = np.meshgrid(np.linspace(-0.5, 0.5, 120), np.linspace(-0.5, 0.5, 120))
    floor = np.column_stack([xs.ravel(), ys.ravel(), np.full(xs.size, 0.75)])
    with pytest.raises(ValueError, match="no object"):
        infer_shape(floor, [0.0, 0.0, 0.0])


def _status(argv) -> int:
    try:
        return main(argv)
    except SystemExit as e:  # argparse's own errors
        return e.code


@pytest.mark.parametrize("argv, message", [
    (["map", "README.md", "--output", "OUT"], "must be a .pcd or a .toml"),
    (["map", "missing.pcd", "--output", "OUT"], "does not exist"),
    (["map", "missing.pcd", "--output", "OUT", "--preset", "other"], "invalid choice"),
])
def test_map_errors_are_one_line_with_status_2(tmp_path, capsys, argv, message):
    argv = [str(tmp_path / "o") if a == "OUT" else a for a in argv]
    assert _status(argv) == 2
    errors = [line for line in capsys.readouterr().err.splitlines() if "error" in line]
    assert len(errors) == 1 and message in errors[0] and errors[0].startswith("pretouch map: error:")


def test_a_scene_map_adds_one_pretouch_probe_of_the_target(tmp_path):
    """Fig. 5.5: the sideways probe of the paper box stops on its seashell detection, and the
    detection raises the map where the box's face is."""
    assert main(["map", str(SCENES / "reactive_grasp.toml"), "--output", str(tmp_path)]) == 0
    s = json.loads((tmp_path / "summary.json").read_text())
    assert s["probe"]["stop_reason"] == "seashell" and s["probe"]["detections"] == 1
    assert (tmp_path / "fig5_5.png").stat().st_size > 10_000
    # An object wider than the open gripper is not probed, and the summary says why.
    assert main(["map", str(SCENES / "juice_bottle.toml"), "--output", str(tmp_path / "b")]) == 0
    assert "wide" in json.loads((tmp_path / "b" / "summary.json").read_text())["probe"]["skipped"]
