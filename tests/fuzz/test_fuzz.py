"""``make fuzz``: the fuzz targets with a larger budget and random seeds (see fuzz_targets)."""

from fuzz_targets import test_fuzz_cli_arguments, test_fuzz_scene_parser, test_fuzz_wav_reader  # noqa: F401
