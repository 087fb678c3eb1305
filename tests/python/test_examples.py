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
