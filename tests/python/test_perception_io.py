"""PCD files through pretouch.perception: round trips, the real Kinect cloud, and each
malformed file refused with its own PCDError (PCL 1.13's own reader segfaults, hangs or
returns zeros on several of these)."""

import os
import struct

import numpy as np
import pytest

from pretouch.errors import InputError, PCDError
from pretouch.perception import KINECT_BOX_PCD, load_pcd, parse_pcd, read_pcd, save_pcd

HEADER = ("VERSION 0.7\nFIELDS {fields}\nSIZE {size}\nTYPE {type}\nCOUNT {count}\nWIDTH {n}\nHEIGHT 1\n"
          "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA {data}\n")


def header(fields="x y z", size="4 4 4", type_="F F F", count="1 1 1", n=2, data="binary") -> bytes:
    return HEADER.format(fields=fields, size=size, type=type_, count=count, n=n, data=data).encode()


def test_round_trip_organized_keeps_layout(tmp_path):
    cloud = np.random.default_rng(3).uniform(-1, 1, (4, 5, 3))
    cloud[1, 2] = np.nan
    for kw in ({}, {"binary": False}, {"compressed": True}):
        path = tmp_path / "c.pcd"
        save_pcd(path, cloud, **kw)
        back = load_pcd(path)
        assert back.shape == (4, 5, 3)
        np.testing.assert_allclose(back, cloud, atol=1e-7)  # PCL stores float32
        text = path.read_bytes().split(b"DATA")[0]
        assert b"WIDTH 5" in text and b"HEIGHT 4" in text
    with pytest.raises(ValueError, match="points must have shape"):
        save_pcd(tmp_path / "d.pcd", np.zeros((3, 2)))


def test_colours_and_viewpoint_round_trip(tmp_path):
    pts = np.random.default_rng(1).uniform(0, 1, (6, 3))
    rgb = np.arange(18, dtype=np.uint8).reshape(6, 3) * 13
    save_pcd(tmp_path / "c.pcd", pts, colors=rgb, sensor_origin=[0.1, 0.2, 1.5],
             sensor_orientation=[0.0, 0.0, 1.0, 0.0], compressed=True)
    c = read_pcd(tmp_path / "c.pcd")
    np.testing.assert_array_equal(c.colors, rgb)
    assert c.colors.dtype == np.uint8
    np.testing.assert_allclose(c.sensor_origin, [0.1, 0.2, 1.5], atol=1e-7)
    np.testing.assert_array_equal(c.sensor_orientation, [0, 0, 1, 0])
    points, colors = load_pcd(tmp_path / "c.pcd", colors=True)
    np.testing.assert_array_equal(colors, rgb)
    assert load_pcd(tmp_path / "c.pcd", colors=True)[0].shape == (6, 3)
    save_pcd(tmp_path / "plain.pcd", pts)
    assert read_pcd(tmp_path / "plain.pcd").colors is None


def test_real_kinect_cloud():
    c = read_pcd(KINECT_BOX_PCD)
    assert (c.width, c.height, c.organized) == (640, 480, True)
    assert c.points.shape == (480, 640, 3) and c.colors.shape == (480, 640, 3)
    missing = np.isnan(c.points[..., 2])
    assert 0 < missing.mean() < 0.5  # a real camera drops returns at edges and dark spots
    z = c.points[..., 2][~missing]
    assert 0.5 < np.median(z) < 3.0  # metres, camera frame (z forward)
    np.testing.assert_array_equal(c.sensor_origin, [0, 0, 0])


def test_zero_point_file_written_by_save_pcd_reads_back_empty(tmp_path):
    for binary in (True, False):
        save_pcd(tmp_path / "e.pcd", np.zeros((0, 3)), binary)
        back = load_pcd(tmp_path / "e.pcd")
        assert back.shape == (0, 3)


def test_a_header_with_height_zero_is_an_empty_cloud():
    c = parse_pcd(header(n=5).replace(b"HEIGHT 1", b"HEIGHT 0").replace(b"POINTS 5", b"POINTS 0"))
    assert (c.width, c.height, len(c)) == (0, 1, 0) and c.points.shape == (0, 3)


def test_doubles_and_integers_are_read_as_their_values():
    xyz = np.array([[0.125, -2.5, 1e-3], [3.0, 4.0, 5.0]])
    c = parse_pcd(header(size="8 8 8", type_="F F F") + xyz.astype("<f8").tobytes())
    np.testing.assert_array_equal(c.points, xyz)
    ints = np.array([[-7, 300, 12], [1, 2, 3]], dtype="<i4")
    c = parse_pcd(header(type_="I I I") + ints.tobytes())
    np.testing.assert_array_equal(c.points, ints.astype(float))
    u8 = np.array([[1, 2, 3], [250, 251, 252]], dtype=np.uint8)
    c = parse_pcd(header(size="1 1 1", type_="U U U") + u8.tobytes())
    np.testing.assert_array_equal(c.points, u8.astype(float))


def test_ascii_rgb_as_pcl_writes_it(tmp_path):
    # PCL writes a packed colour as its integer; older writers as the float with its bits.
    as_float = struct.unpack("<f", struct.pack("<I", 0x00FF8001))[0]
    text = header(fields="x y z rgb", size="4 4 4 4", type_="F F F F", count="1 1 1 1", data="ascii")
    text += f"0 0 1 {0x00102030}\n0 0 1 {as_float!r}\n".encode()
    c = parse_pcd(text)
    np.testing.assert_array_equal(c.colors, [[0x10, 0x20, 0x30], [0xFF, 0x80, 0x01]])


@pytest.mark.parametrize("content, message", [
    (b"", "is empty \\(0 bytes\\)"),
    (b"RIFF\x24\x00\x00\x00WAVEfmt \x10\x00\x00\x00", "binary bytes in the header"),
    (b"ply\nformat binary_little_endian 1.0\nelement vertex 3\n", "unknown keyword 'ply'"),
    (header(n=2000000000), "exceeds the limit of 50000000"),
    (header() + b"\x00" * 7, "truncated: DATA binary needs 24 bytes \\(2 points x 12 bytes\\), the file has 7"),
    (header(fields="a b c"), "has no field 'x' \\(FIELDS a b c\\)"),
    (header(fields="x y rgb"), "has no field 'z'"),
    (header(data="ascii") + b"1 2 3\n", "truncated: DATA ascii has 1 points, WIDTH x HEIGHT declare 2"),
])
def test_malformed_files_get_their_own_message(tmp_path, content, message):
    path = tmp_path / "bad.pcd"
    path.write_bytes(content)
    with pytest.raises(PCDError, match=message):
        read_pcd(path)


def test_random_bytes_are_refused(tmp_path):
    rng = np.random.default_rng(7)
    for i in range(20):
        path = tmp_path / f"r{i}.pcd"
        path.write_bytes(rng.integers(0, 256, int(rng.integers(1, 4000)), dtype=np.uint8).tobytes())
        with pytest.raises(PCDError):
            read_pcd(path)


def test_paths_that_are_not_pcd_files(tmp_path):
    (tmp_path / "x.pcd").mkdir()
    with pytest.raises(PCDError, match="is a directory"):
        read_pcd(tmp_path / "x.pcd")  # PCL 1.13 hangs here
    with pytest.raises(PCDError, match="does not exist"):
        load_pcd(tmp_path / "missing.pcd")
    fifo = tmp_path / "fifo.pcd"
    os.mkfifo(fifo)
    with pytest.raises(PCDError, match="not a regular file"):
        read_pcd(fifo)  # opening a FIFO for reading would block
    with pytest.raises(InputError, match="path must be a str"):
        read_pcd(42)
    with pytest.raises(InputError, match="data must be bytes"):
        parse_pcd("VERSION 0.7")
    assert issubclass(PCDError, ValueError)


def test_writing_is_atomic_and_names_bad_targets(tmp_path):
    path = tmp_path / "c.pcd"
    save_pcd(path, np.zeros((3, 3)))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.pcd"]  # no temporary left
    with pytest.raises(PCDError, match="the folder .* does not exist"):
        save_pcd(tmp_path / "missing" / "c.pcd", np.zeros((3, 3)))
    with pytest.raises(PCDError, match="it is a directory"):
        save_pcd(tmp_path, np.zeros((3, 3)))
    with pytest.raises(InputError, match="compressed must be used with binary=true"):
        save_pcd(path, np.zeros((3, 3)), binary=False, compressed=True)
    assert len(load_pcd(path)) == 3  # the old file survives a refused write
