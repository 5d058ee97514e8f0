"""A run streams its design: episodes drawn as workers free up, never listed; a store
knows its episodes by index, one bit each, and streams its journal."""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Iterator
from typing import Any

import numpy as np
import pytest

from iapf.errors import IapfError
from iapf.experiments import Design, InProcess, RecordStore, load_records, run_experiment
from iapf.experiments.executors import chunked
from iapf.experiments.records import CSV_NAME, EpisodeSet, schema_for
from iapf.experiments.worker import run_episodes


def test_chunks_are_drawn_one_at_a_time_from_an_endless_iterator():
    chunks = chunked(itertools.count(), 3)
    assert next(chunks) == [0, 1, 2]
    assert next(chunks) == [3, 4, 5]
    assert list(chunked(iter(range(5)), 2)) == [[0, 1], [2, 3], [4]]


def test_the_design_streams_the_same_episodes_it_lists():
    d = Design(("builtin:wall,u-trap",), methods=("apf", "iapf"), grid={"eta": [4, 8]})
    listed = d.episodes()
    streamed = d.iter_episodes()
    assert isinstance(streamed, Iterator)
    assert [e.key for e in streamed] == [e.key for e in listed]
    assert [e.index for e in listed] == list(range(8)) and d.count() == 8


class _Lazy:
    """An executor that runs one chunk of two, and checks it was handed an iterator it can
    pull from (not a list) and that the run asks for records before it is exhausted."""

    name, workers = "lazy", 1

    def __init__(self) -> None:
        self.pulled = 0

    def run(
        self, episodes: Iterable[Any], notify: Any, total: int | None = None
    ) -> Iterator[list[dict[str, Any]]]:
        assert not isinstance(episodes, list | tuple)
        for c in chunked(episodes, 2):
            self.pulled += len(c)
            yield run_episodes(c)

    def close(self) -> None:
        pass


def test_a_run_never_lists_its_episodes(tmp_path, monkeypatch):
    def listed(self):
        raise AssertionError("run_experiment listed the design's episodes")

    monkeypatch.setattr(Design, "episodes", listed)
    d = Design(("builtin:wall,u-trap,gnron",), methods=("iapf",))
    ex = _Lazy()
    report = run_experiment(d, tmp_path / "r", ex, progress=False)
    assert (report.total, report.recorded, ex.pulled) == (3, 3, 3)
    again = run_experiment(d, tmp_path / "r", _Lazy(), progress=False)
    assert (again.already, again.recorded) == (3, 0)


def test_the_episode_set_holds_indices_one_bit_each():
    s = EpisodeSet.of(np.array([5, 0, 2000], dtype=np.int64))
    assert len(s) == 3 and 2000 in s and 1999 not in s and -1 not in s and "5" not in s
    s.add(2000)  # already there
    s.add(7)
    assert list(s) == [0, 5, 7, 2000] and s.below(6) == 2 and len(s) == 4


def _row(i: int, schema) -> dict[str, Any]:
    row: dict[str, Any] = {n: None for n in schema.names}
    row.update(episode=i, suite="s", scenario=f"p{i}", method="iapf", params="", seed=0)
    row.update(status="reached", steps=i)
    return row


def test_a_store_reads_episode_indices_and_compacts_by_streaming(tmp_path, monkeypatch):
    import iapf.experiments.records as records

    monkeypatch.setattr(records, "BATCH_BYTES", 256)  # many blocks for a few rows
    schema = schema_for({})
    with RecordStore(tmp_path, schema) as store:
        store.append([_row(i, schema) for i in range(40)])
        store.flush_parts()
        store.append([_row(i, schema) for i in range(40, 60)])
    assert len(list((tmp_path / "records.parquet").iterdir())) == 1  # compacted
    table = load_records(tmp_path / "records.parquet")
    assert table.column("episode").to_pylist() == list(range(60))
    assert table.column("steps").to_pylist() == list(range(60))
    with RecordStore(tmp_path, schema) as store:
        assert len(store.done) == 60 and 59 in store.done and 60 not in store.done
        with pytest.raises(
            IapfError, match=r"episode 3 \('s', 'p3', 'iapf', '', 0\) is recorded twice"
        ):
            store.append([_row(3, schema)])


def test_a_journal_with_an_episode_twice_or_none_is_refused(tmp_path):
    schema = schema_for({})
    with RecordStore(tmp_path, schema) as store:
        store.append([_row(i, schema) for i in range(3)])
    journal = tmp_path / CSV_NAME
    lines = journal.read_text().splitlines(keepends=True)
    journal.write_text("".join(lines + [lines[1]]))
    with pytest.raises(IapfError, match="an episode is recorded twice"):
        with RecordStore(tmp_path, schema):
            pass
    journal.write_text("".join(lines + [lines[1].replace("0,", ",", 1)]))
    with pytest.raises(IapfError, match="a record has no episode index"):
        with RecordStore(tmp_path, schema):
            pass


def test_a_folder_with_records_beyond_the_design_is_refused(tmp_path):
    d = Design(("builtin:wall",), methods=("iapf",))
    run_experiment(d, tmp_path / "r", InProcess(), progress=False)
    schema = schema_for({})
    with RecordStore(tmp_path / "r", schema) as store:
        store.append([{**_row(9, schema), "scenario": "extra"}])
    with pytest.raises(IapfError, match="holds records of episodes this design does not have"):
        run_experiment(d, tmp_path / "r", InProcess(), progress=False)


def test_the_manifest_digest_is_the_one_earlier_versions_wrote():
    import hashlib

    from iapf.experiments.runner import _digest

    d = Design(
        ("builtin:wall,u-trap",), methods=("apf", "iapf"), grid={"eta": [4, 8.5]},
        seeds=(0, 1, 12), perturb=0.2,
    )  # fmt: skip
    h = hashlib.sha256()
    for ep in d.episodes():  # as 0.2 computed it, episode by episode
        h.update(repr(ep.key).encode())
    assert _digest(d.key_texts()) == h.hexdigest()
    assert len(list(d.key_texts())) == d.count() == 24
