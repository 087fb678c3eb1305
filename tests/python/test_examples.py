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
    assert "valid" in capsys.readouterr().out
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
    assert scope["icp"]["rmse"] < 1e-6 and scope["icp"]["converged"]
    assert isinstance(scope["lift"].held, bool)
