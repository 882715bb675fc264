"""read_once: a batch job's second read of an interim or processed file comes from memory, as a fresh copy, and a
rewritten file (the atomic writers make a new one) is read again."""

from __future__ import annotations

import numpy as np

from analysis.processing import ingest


def _reader(calls):
    def read(path):
        calls.append(path)
        return {"values": np.loadtxt(path), "flags": ["a"]}

    return read


def test_second_read_is_a_copy_from_memory(tmp_path):
    path = tmp_path / "run.txt"
    np.savetxt(path, np.arange(6.0))
    calls: list = []
    read = _reader(calls)
    first = ingest.read_once(path, read)
    first["values"][0] = 99.0
    first["flags"].append("changed by the caller")
    second = ingest.read_once(path, read)
    assert len(calls) == 1
    np.testing.assert_array_equal(second["values"], np.arange(6.0))
    assert second["flags"] == ["a"]


def test_a_replaced_file_is_read_again(tmp_path):
    path = tmp_path / "run.txt"
    np.savetxt(path, np.arange(6.0))
    calls: list = []
    read = _reader(calls)
    ingest.read_once(path, read)
    tmp = tmp_path / "run.txt.tmp"
    np.savetxt(tmp, np.arange(6.0) + 1.0)  # the same size: an atomic replace gives a new inode
    tmp.replace(path)
    np.testing.assert_array_equal(ingest.read_once(path, read)["values"], np.arange(6.0) + 1.0)
    assert len(calls) == 2


def test_a_missing_file_is_the_readers_error(tmp_path):
    def read(path):
        raise FileNotFoundError(f"{path}: no interim file")

    try:
        ingest.read_once(tmp_path / "missing.h5", read)
    except FileNotFoundError as exc:
        assert "no interim file" in str(exc)
    else:
        raise AssertionError("expected the reader's error")
