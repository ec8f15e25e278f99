"""load_feedback_log(path, as_array=True): the feedback log as a NumPy structured array."""

import json

import numpy as np
import pytest

import gairl

HEADER = {"format": "gairl-feedback-log", "version": 1, "run": "r1", "env": "CartPole-v1",
          "scale": 2, "created": "2026-12-18T00:00:00Z", "meta": {"seed": 3}}
EVENT = {"run": "r1", "episode": 0, "step": 4, "value": -1.0, "source": "person",
         "time_given": 1.5, "time_received": 1.6, "weight": 1.0, "press": 0,
         "received_episode": 0, "received_step": 5}


def test_feedback_log_as_structured_array(tmp_path):
    path = tmp_path / "feedback.jsonl"
    second = dict(EVENT, run="run-two", episode=3, step=7, value=2.0, source="simulated",
                  weight=0.25, press=12, received_episode=3, received_step=9)
    path.write_text("\n".join(json.dumps(x) for x in (HEADER, EVENT, second)) + "\n{\"run\"")
    arr = gairl.load_feedback_log(path, as_array=True)
    assert isinstance(arr, np.ndarray) and arr.shape == (2,)
    assert arr.dtype.names == tuple(name for name, _ in gairl.data.FEEDBACK_FIELDS)
    assert arr.dtype["run"] == np.dtype("U7") and arr.dtype["source"] == np.dtype("U9")
    assert arr.dtype["value"] == np.float64 and arr.dtype["press"] == np.int64
    assert arr.dtype["step"] == np.int32
    assert list(arr["run"]) == ["r1", "run-two"] and list(arr["source"]) == ["person", "simulated"]
    assert np.array_equal(arr["step"], [4, 7]) and np.array_equal(arr["value"], [-1.0, 2.0])
    assert np.array_equal(arr["weight"], [1.0, 0.25]) and np.array_equal(arr["press"], [0, 12])
    assert np.array_equal(arr["received_step"], [5, 9])
    assert arr["time_received"][0] == 1.6
    # The same events as the list of dicts, field by field.
    as_list = gairl.load_feedback_log(path)
    for row, event in zip(arr, as_list):
        assert {name: row[name].item() for name in arr.dtype.names} == dict(event, tag="")
    assert arr.header == as_list.header and arr.torn_tail and "feedback.jsonl" in arr.warning
    bad = arr[arr["value"] < 0]  # a selection keeps the log's attributes
    assert len(bad) == 1 and bad.header["env"] == "CartPole-v1"


def test_empty_and_malformed_logs(tmp_path):
    path = tmp_path / "feedback.jsonl"
    path.write_text(json.dumps(HEADER) + "\n")
    arr = gairl.load_feedback_log(path, as_array=True)
    assert arr.shape == (0,) and arr.dtype.names[0] == "run" and not arr.torn_tail
    path.write_text(json.dumps(HEADER) + "\n" + json.dumps(dict(EVENT, value=3.0)) + "\n")
    with pytest.raises(gairl.IoError, match="feedback.jsonl"):
        gairl.load_feedback_log(path, as_array=True)
