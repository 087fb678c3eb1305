"""The examples run (so they cannot rot) and give the results they claim."""

import pathlib
import sys

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples"


def test_plan_folder_in_parallel_processes(capsys, monkeypatch):
    # Import by name so worker processes can unpickle the example's functions.
    monkeypatch.syspath_prepend(str(EXAMPLES))
    import plan_folder

    results = plan_folder.main(["--samples", "6", "--workers", "2"])
    assert [pathlib.Path(p).name for p, _ in results] == ["ball.ply", "bar.ply", "marker.ply"]
    assert all(len(r) == 6 for _, r in results)
    printed = capsys.readouterr().out.splitlines()
    # One line per object with its own valid count; every demo object is graspable.
    for (path, result), line in zip(results, printed):
        valid = sum(g.valid for g in result.grasps)
        assert valid >= 1, f"{path}: no valid grasp"
        assert line.startswith(pathlib.Path(path).name) and f"{valid:>3}/6 valid" in line, line
        assert "no valid grasp" not in line
    sys.modules.pop("plan_folder", None)


def test_readme_python_block_runs(tmp_path, monkeypatch):
    readme = (EXAMPLES.parent / "README.md").read_text()
    blocks = readme.split("```python\n")[1:]
    assert blocks, "README has a python block"
    code = blocks[0].split("```")[0]
    monkeypatch.chdir(tmp_path)
    scope: dict = {}
    exec(compile(code, "README.md", "exec"), scope)
    assert (tmp_path / "cloud.ply").exists()
    assert scope["result"].grasps[0].valid
    import numpy as np

    icp = scope["icp"]
    assert icp["converged"] and icp["rmse"] < 1e-6
    # ICP undid the README's known motion (0.1 rad, a few mm), not a no-op on an aligned pair.
    assert not np.allclose(scope["move"], np.eye(4))
    assert np.allclose(np.asarray(icp["transform"]) @ scope["move"], np.eye(4), atol=1e-6)
    # The best grasp on the README's 2 cm marker holds in the lift test.
    assert scope["lift"].held is True
