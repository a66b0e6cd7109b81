"""Table 5.1 with the map's pretouch model overridden (``--pretouch-spread``)."""

import pytest

from pretouch.experiments import ch5


def test_the_override_goes_into_the_config_only_when_given():
    plain = ch5.table51_tasks(2)
    spread = ch5.table51_tasks(2, pretouch_spread="deployed_rays")
    assert all("pretouch_spread" not in c for c, _ in plain)  # the presets' task ids are unchanged
    assert all(c["pretouch_spread"] == "deployed_rays" for c, _ in spread)
    assert [s for _, s in plain] == [s for _, s in spread]  # the same scenes


def test_a_bad_override_is_refused_before_any_trial(tmp_path):
    with pytest.raises(ValueError, match="^pretouch_spread must be"):
        ch5.write_table51(tmp_path, trials=1, pretouch_spread="cone", workers=1)
    assert not any(tmp_path.iterdir())
    with pytest.raises(SystemExit):
        ch5.main(["--pretouch-spread", "cone"])


def test_the_override_reaches_the_framework_s_map_params(monkeypatch):
    seen = []
    real = ch5.run_framework
    monkeypatch.setattr(ch5, "run_framework", lambda robot, params: seen.append(params) or real(robot, params))
    base = {"object": "juice_bottle", "condition": "baseline", "preset": "thesis"}
    a = ch5.table51_trial(base, 3)
    b = ch5.table51_trial({**base, "pretouch_spread": "deployed_rays"}, 3)
    assert [p.map.pretouch_spread for p in seen] == ["none", "deployed_rays"]
    assert a == b  # a trial that never probes is not changed by the pretouch model
