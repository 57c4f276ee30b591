"""scripts/frames_report.py: one row per frame option from its records, the
worst sequence against sift frames, the oracle's gap closed, and the choice."""
import importlib.util
import json
import os

SCRIPT = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "frames_report.py")
spec = importlib.util.spec_from_file_location("frames_report", SCRIPT)
frames_report = importlib.util.module_from_spec(spec)
spec.loader.exec_module(frames_report)


def write(path, data):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data))


def records(root, tag, ms, seq, graf, oracle):
    R = root / "frames"
    write(R / f"homography-{tag}.json", {"overall": {"matching_score": ms, "recall": ms * 2},
                                         "sequences": {s: {"matching_score": v} for s, v in seq.items()}})
    for k, c in zip(range(2, 7), graf):
        write(R / f"graf1-{k}-{tag}.json", {"correct": c})
    write(R / f"frame-oracle-frames-{tag}.json",
          {"mean": oracle, "frames": {"orientation_error_median_deg": 4.0, "orientation_error_above_15deg": 0.2}})


def test_rows_gap_and_choice(tmp_path, capsys):
    records(tmp_path, "sift", 0.24, {"graf": 0.16, "leuven": 0.39}, [1645, 980, 525, 122, 21],
            {"detected": 0.24, "orientation": 0.25, "frame": 0.28, "affine": 0.30})
    records(tmp_path, "affnet-orinet", 0.26, {"graf": 0.20, "leuven": 0.38}, [1700, 1100, 700, 250, 80],
            {"detected": 0.26, "orientation": 0.27, "frame": 0.27, "affine": 0.31})
    (tmp_path / "frames" / "validation").mkdir()
    (tmp_path / "frames" / "validation" / "CHOICE.md").write_text("Chosen: **affnet+orinet**.\n")
    frames_report.main([str(tmp_path)])
    out = capsys.readouterr().out
    assert "| sift | 24.0 | 48.0 |  |  | 1645 | 980 | 525 | 122 | 21 |" in out
    assert "| affnet+orinet | 26.0 | 52.0 | leuven -1.0 | -1.0 | 1700 | 1100 | 700 | 250 | 80 |" in out
    assert "| affnet+orinet | 26.0 | 27.0 | 27.0 | 31.0 | 50 % |" in out  # (26 - 24) / (28 - 24)
    assert "Chosen: **affnet+orinet**." in out


def test_no_records_says_so(tmp_path, capsys):
    frames_report.main([str(tmp_path)])
    assert "No records yet" in capsys.readouterr().out
