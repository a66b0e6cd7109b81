"""The one command line: every command listed, examples in --help, every error one line
with exit status 2, no traceback, no files left behind."""

import argparse
import os
import re
import subprocess
import sys

import numpy as np
import pytest

from pretouch import cli
from pretouch.cli import main
from pretouch.io import write_wav

COMMANDS = ("demo", "read", "peak-bias", "cosim", "render", "record", "reproduce")


def _wav(path, seconds=0.2):
    rng = np.random.default_rng(5)
    write_wav(path, 44100, rng.uniform(-0.5, 0.5, (int(44100 * seconds), 2)))
    return path


def _one_line_error(err: str, command: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert lines and lines[-1].startswith(f"pretouch {command}: error: "), err
    assert "Traceback" not in err
    return lines[-1]


def test_read_writes_csv(tmp_path):
    x = np.random.default_rng(5).uniform(-0.5, 0.5, (4096 * 2, 2))
    write_wav(tmp_path / "a.wav", 44100, x)
    assert main(["read", str(tmp_path / "a.wav"), "--output", str(tmp_path / "r.csv")]) == 0
    lines = (tmp_path / "r.csv").read_text().splitlines()
    assert lines[0] == "time_s,frequency_hz,snr_db" and len(lines) == 1 + 4
    t, f, _ = map(float, lines[1].split(","))
    assert abs(t - 2048 / 44100) < 1e-6 and 6000 <= f <= 12000
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []  # no temp file


def test_help_lists_every_command(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--help"])
    assert e.value.code == 0
    out = capsys.readouterr().out
    assert all(f"    {name} " in out for name in COMMANDS), out


@pytest.mark.parametrize("command", COMMANDS)
def test_each_command_help_shows_an_example(command, capsys):
    with pytest.raises(SystemExit) as e:
        main([command, "--help"])
    assert e.value.code == 0
    out = capsys.readouterr().out
    assert re.search(rf"examples?:\s*\n\s+pretouch {command}\b", out), out


def test_a_command_is_one_registration(monkeypatch, capsys):
    def add_echo_parser(subparsers):
        p = subparsers.add_parser("echo", help="say it back")
        p.add_argument("word")
        p.set_defaults(func=lambda args: print(args.word) or 0)
        return p

    monkeypatch.setattr(cli, "COMMANDS", cli.COMMANDS + (add_echo_parser,))
    assert main(["echo", "hi"]) == 0
    assert capsys.readouterr().out == "hi\n"


def test_missing_file_is_a_one_line_error(tmp_path, capsys):
    assert main(["read", str(tmp_path / "missing.wav")]) == 2
    line = _one_line_error(capsys.readouterr().err, "read")
    assert "path must be a readable WAV file" in line and "missing.wav" in line


def test_read_refuses_to_overwrite_its_input(tmp_path, capsys):
    wav = _wav(tmp_path / "x.wav")
    before = wav.read_bytes()
    os.symlink(wav, tmp_path / "alias.wav")
    for target in (wav, tmp_path / "alias.wav", tmp_path / "." / "x.wav"):
        assert main(["read", str(wav), "--output", str(target)]) == 2
        assert "would overwrite the recording" in _one_line_error(capsys.readouterr().err, "read")
    assert wav.read_bytes() == before


def test_read_output_in_a_missing_folder_creates_it(tmp_path):
    wav = _wav(tmp_path / "x.wav")
    out = tmp_path / "new" / "deeper" / "r.csv"
    assert main(["read", str(wav), "--output", str(out)]) == 0
    assert out.read_text().startswith("time_s,")


@pytest.mark.parametrize("command", [["cosim"], ["peak-bias"], ["demo"], ["render", "s.toml", "-o", "x"],
                                     ["record", "s.toml"], ["reproduce", "ch3"]])
@pytest.mark.parametrize("seed", ["4294967296", "-1", "1e23", "2.5", "0x10"])
def test_seeds_outside_32_bits_are_refused_by_the_parser(command, seed, capsys):
    # Before, --seed 4294967296 silently ran seed 0.
    with pytest.raises(SystemExit) as e:
        main([*command, "--seed", seed])
    assert e.value.code == 2
    line = _one_line_error(capsys.readouterr().err, command[0])
    assert "--seed" in line and "[0, 4294967295]" in line


def test_largest_seed_is_accepted():
    assert cli.seed_type("4294967295") == 2**32 - 1
    with pytest.raises(argparse.ArgumentTypeError):
        cli.seed_type("4294967296")


def test_bad_argument_is_one_line_without_usage(capsys):
    with pytest.raises(SystemExit) as e:
        main(["cosim", "--board", "sonar"])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "usage" not in err
    _one_line_error(err, "cosim")


def test_cosim_corrected_optical_is_not_available(capsys):
    assert main(["cosim", "--variant", "corrected", "--board", "optical"]) == 2
    line = _one_line_error(capsys.readouterr().err, "cosim")
    assert "'corrected' is not available for board 'optical'" in line


def test_cosim_without_out_leaves_nothing_behind(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    monkeypatch.setattr("tempfile.tempdir", None)  # re-read TMPDIR
    monkeypatch.chdir(tmp_path)
    assert main(["cosim", "--seconds", "0.1"]) == 0
    assert "rate 10583" in capsys.readouterr().out
    assert list(tmp_path.iterdir()) == []


def test_cosim_out_folder_is_created(tmp_path):
    out = tmp_path / "a" / "b"
    assert main(["cosim", "--seconds", "0.1", "--out", str(out)]) == 0
    assert (out / "buffers.bin").stat().st_size % 512 == 0 and (out / "channels.wav").exists()


def test_cosim_without_the_firmware_build_says_how_to_get_it(monkeypatch, tmp_path, capsys):
    from pretouch.firmware import cosim

    monkeypatch.delenv("PRETOUCH_FW_COSIM", raising=False)
    monkeypatch.setattr("shutil.which", lambda name: None)
    monkeypatch.setattr(cosim, "__file__", str(tmp_path / "site" / "pretouch" / "firmware" / "cosim.py"))
    assert main(["cosim"]) == 2
    assert "make build" in _one_line_error(capsys.readouterr().err, "cosim")


def test_unexpected_error_is_one_line_unless_asked(monkeypatch, capsys):
    def boom(args):
        raise TypeError("boom")

    monkeypatch.setattr(cli, "_peak_bias", boom)
    assert main(["peak-bias"]) == 2
    assert "TypeError: boom" in _one_line_error(capsys.readouterr().err, "peak-bias")
    assert main(["--traceback", "peak-bias"]) == 2
    assert "Traceback" in capsys.readouterr().err


def test_interrupt_exits_130(monkeypatch, capsys):
    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "_peak_bias", interrupted)
    assert main(["peak-bias"]) == 130
    assert capsys.readouterr().err.strip() == "pretouch peak-bias: interrupted"


def _run(*args, **kw):
    return subprocess.run([sys.executable, "-m", "pretouch", *args], capture_output=True, text=True,
                          timeout=120, **kw)


def test_closed_pipe_exits_quietly(tmp_path):
    wav = _wav(tmp_path / "long.wav", seconds=60.0)  # about 1,300 lines of CSV
    p = subprocess.Popen([sys.executable, "-m", "pretouch", "read", str(wav)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE)
    assert p.stdout.readline() == b"time_s,frequency_hz,snr_db\n"
    p.stdout.close()  # as `| head -1` does
    err = p.stderr.read().decode()
    assert p.wait(timeout=120) == 0
    assert err == ""


def test_python_m_pretouch_is_the_same_cli(tmp_path):
    r = _run("cosim", "--seed", "4294967296")
    assert r.returncode == 2 and r.stderr.startswith("pretouch cosim: error: argument --seed")
    r = _run("render", str(tmp_path / "none.toml"), "-o", str(tmp_path / "o"))
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.strip().splitlines()[-1].startswith("pretouch render: error: ")
    r = subprocess.run([sys.executable, "-m", "pretouch.firmware.cosim", "--board", "optical",
                        "--variant", "corrected"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "pretouch cosim: error: variant" in r.stderr


def test_render_through_the_cli_creates_its_folder(tmp_path, capsys):
    scene = os.path.join(os.path.dirname(__file__), "..", "..", "scenes", "coffee_press.toml")
    out = tmp_path / "a" / "b"
    assert main(["render", scene, "--output", str(out), "--seed", "4294967295"]) == 0
    captured = capsys.readouterr()
    assert captured.out.startswith("wrote ") and "rendering" in captured.err  # progress on stderr
    for name in ("scene.png", "depth.png", "cloud.png", "cloud.pcd"):
        assert (out / name).stat().st_size > 0, name
