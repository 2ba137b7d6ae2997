"""Columnar logging: a trial's per-decision data goes out in one ``send_columns`` per entity.

Logging row by row cost ~0.7 ms per bar chart alone (rerun builds its arrow arrays in Python
for every call); buffering a trial and sending columns cuts the recorder's per-decision cost
several-fold. ``bar_column`` builds BarChart values for many rows at once, which rerun's
Python API does not offer (``BarChart.columns`` takes one tensor); it relies on rerun's arrow
layout of TensorData, pinned by the exact rerun-sdk version and checked in the tests.
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np
import pyarrow as pa
import rerun as rr
from rerun.components import TensorDataBatch

from tamwg_mj.recording import paths as P

_TENSOR = TensorDataBatch._ARROW_DATATYPE


class _Arrow:
    """An arrow array in the shape rerun's ComponentColumn accepts."""

    def __init__(self, array: pa.Array) -> None:
        self.array = array

    def as_arrow_array(self) -> pa.Array:
        return self.array


def tensor_rows(rows: np.ndarray) -> pa.Array:
    """Rows (N, K) as N one-dimensional TensorData values (float32)."""
    rows = np.ascontiguousarray(rows, dtype=np.float32)
    n, k = rows.shape
    shape = pa.ListArray.from_arrays(pa.array(np.arange(n + 1, dtype=np.int32)),
                                     pa.array(np.full(n, k, dtype=np.uint64)))
    values = pa.ListArray.from_arrays(pa.array(np.arange(n + 1, dtype=np.int32) * k),
                                      pa.array(rows.ravel()))
    union = _TENSOR.field("buffer").type
    tag = [f.name for f in union].index("F32")
    children = [pa.nulls(0, type=f.type) for f in union]
    children[tag] = values.cast(union[tag].type)
    buffer = pa.Array.from_buffers(
        type=union, length=n, children=children,
        buffers=[None, pa.array(np.full(n, tag, dtype=np.int8)).buffers()[1],
                 pa.array(np.arange(n, dtype=np.int32)).buffers()[1]])
    return pa.StructArray.from_arrays(
        [shape.cast(_TENSOR.field("shape").type),
         pa.nulls(n, type=_TENSOR.field("names").type), buffer], fields=list(_TENSOR))


def bar_column(rows: np.ndarray) -> rr.ComponentColumn:
    """BarChart values for N rows, one 1-D chart per row."""
    return rr.ComponentColumn(rr.BarChart.descriptor_values(), _Arrow(tensor_rows(rows)),
                              lengths=np.ones(len(rows), dtype=np.int32))


class TrialBuffer:
    """Per-decision rows of one trial, sent as columns by ``flush``."""

    def __init__(self) -> None:
        self.clear()

    def clear(self) -> None:
        self.seq: list[int] = []
        self.sim: list[float] = []
        self.bars: dict[str, list[np.ndarray]] = defaultdict(list)
        self.scalars: dict[str, list[np.ndarray]] = defaultdict(list)
        self.poses: dict[str, list[tuple[np.ndarray, np.ndarray]]] = defaultdict(list)
        self.paths: list[np.ndarray] = []
        # Rows that exist only at some decisions: (row index, payload).
        self.images: dict[str, list[tuple[int, bytes]]] = defaultdict(list)
        self.graphs: list[tuple[int, dict]] = []

    def __len__(self) -> int:
        return len(self.seq)

    def flush(self, rec: rr.RecordingStream) -> None:
        if not self.seq:
            return
        seq, sim = np.asarray(self.seq), np.asarray(self.sim)

        def send(entity: str, columns: list, rows: np.ndarray | slice = slice(None)) -> None:
            rec.send_columns(entity, indexes=[
                rr.TimeColumn(P.DECISION_TIMELINE, sequence=seq[rows]),
                rr.TimeColumn(P.SIM_TIMELINE, duration=sim[rows])], columns=columns)

        for key, rows in self.bars.items():
            send(f"{P.SCHEMAS}/{key}", [bar_column(np.stack(rows))])
        for entity, values in self.scalars.items():
            send(entity, rr.Scalars.columns(scalars=np.asarray(values, dtype=float)))
        for entity, poses in self.poses.items():
            send(entity, rr.Arrows2D.columns(origins=np.stack([o for o, _ in poses]),
                                             vectors=np.stack([v for _, v in poses])))
        send(P.PATH, rr.LineStrips2D.columns(strips=self.paths))
        for name, shots in self.images.items():
            idx = np.array([i for i, _ in shots])
            send(f"{P.CAMERA}/{name}", rr.EncodedImage.columns(
                blob=[b for _, b in shots], media_type=["image/jpeg"] * len(shots)), idx)
        if self.graphs:
            self._send_graphs(send)
        self.clear()

    def _send_graphs(self, send) -> None:
        idx = np.array([i for i, _ in self.graphs])
        g = [gr for _, gr in self.graphs]
        nodes = rr.GraphNodes.columns(
            node_ids=[n for gr in g for n in gr["ids"]],
            positions=np.concatenate([gr["positions"] for gr in g]),
            colors=np.concatenate([gr["colors"] for gr in g]),
            radii=np.concatenate([gr["radii"] for gr in g]),
            labels=[lb for gr in g for lb in gr["labels"]],
        ).partition([len(gr["ids"]) for gr in g])
        edges = rr.GraphEdges.columns(edges=[e for gr in g for e in gr["edges"]]
                                      ).partition([len(gr["edges"]) for gr in g])
        send(P.GRAPH, [*nodes, *edges], idx)
