"""dexplan.assembly and dexplan.envs: the insertion environment, DDPG/TD3
training, policy files, and the Gymnasium environment (thesis ch. 10)."""

import doctest
import json

import numpy as np
import pytest

import dexplan
import dexplan.assembly as asm


def test_env_steps_and_inserts_with_a_servo():
    env = asm.InsertionEnv()
    obs = env.reset(3)
    assert obs.shape == (env.obs_dim,) == (9,)
    for _ in range(env.horizon):
        # Centre over the nominal hole (obs[:3] in mm), then push down.
        lateral = np.hypot(obs[0], obs[1])
        down = -0.5 if lateral < 0.02 or obs[2] < 6.0 else 0.0
        action = [float(np.clip(-obs[0], -1, 1)), float(np.clip(-obs[1], -1, 1)), down]
        obs, reward, terminated, truncated, info = env.step(action)
        assert np.isfinite(reward) and np.all(np.isfinite(obs))
        if terminated or truncated:
            break
    assert terminated and info["inserted"], info


def test_bad_actions_and_variants_raise():
    env = asm.InsertionEnv()
    env.reset(0)
    with pytest.raises(dexplan.InvalidInputError):
        env.step([0.0, float("nan"), 0.0])
    with pytest.raises(dexplan.InvalidInputError):
        env.step([0.0, 0.0])
    with pytest.raises(dexplan.InvalidInputError, match="variant"):
        asm.InsertionEnv(variant="no-such")


def test_train_writes_a_policy_that_evaluates(tmp_path):
    out = tmp_path / "p.json"
    s = asm.train("lego-2x2", algo="ddpg", seed=2, episodes=3, out=out, stop_after=0)
    assert s["rollouts"] == 3 and len(s["returns"]) == 3 and s["env_steps"] > 0
    assert json.loads(out.read_text())["schema"] == "dexplan.assembly-policy/1"
    r = asm.evaluate(out, variant="clearance-0", episodes=2)
    assert r["episodes"] == 2 and r["successes"] == 0  # zero clearance blocks
    with pytest.raises(dexplan.FileError):
        asm.train("lego-2x2", episodes=1, out=out)


def test_corrupt_policy_file_raises_naming_it(tmp_path):
    bad = tmp_path / "corrupt.json"
    bad.write_text("{not json")
    with pytest.raises(dexplan.ParseError, match="corrupt.json"):
        asm.evaluate(bad)


def test_module_example_runs():
    failures, tried = doctest.testmod(asm)
    assert tried > 0 and failures == 0


def test_gymnasium_env_passes_check_env():
    gymnasium = pytest.importorskip("gymnasium", reason="gymnasium is not installed")
    import dexplan.envs  # noqa: F401  (registers dexplan/LegoInsert-v0)
    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make("dexplan/LegoInsert-v0")
    check_env(env.unwrapped)
    obs, _ = env.reset(seed=5)
    obs2, _ = env.reset(seed=5)
    assert np.array_equal(obs, obs2)
    assert env.observation_space.contains(obs)


def test_envs_module_example_runs():
    pytest.importorskip("gymnasium", reason="gymnasium is not installed")
    import dexplan.envs

    failures, tried = doctest.testmod(dexplan.envs)
    assert tried > 0 and failures == 0


def test_guided_ddpg_trains_checkpoints_and_resumes(tmp_path):
    ck = tmp_path / "ck.json"
    # One epoch: 4 semi-supervisor batches of 5 rollouts, then 21 actor rollouts.
    s = asm.train("lego-2x2", algo="guided-ddpg", seed=4, episodes=41, stop_after=0, checkpoint=ck)
    assert s["rollouts"] == 41 and sum(s["supervised"]) == 20
    assert json.loads(ck.read_text())["epoch"] == 1
    r = asm.train("lego-2x2", algo="guided-ddpg", seed=4, episodes=43, stop_after=0, resume=ck, checkpoint=ck)
    assert r["rollouts"] == 43 and r["returns"][:41] == s["returns"]
    with pytest.raises(dexplan.InvalidInputError, match="guided-ddpg"):
        asm.train("lego-2x2", algo="td3", episodes=1, checkpoint=tmp_path / "x.json")
    with pytest.raises(dexplan.InvalidInputError, match="decay"):
        asm.train("lego-2x2", algo="guided-ddpg", episodes=1, decay=0.0)
    with pytest.raises(dexplan.InvalidInputError, match="seed"):
        asm.train("lego-2x2", algo="guided-ddpg", seed=5, episodes=50, resume=ck)
