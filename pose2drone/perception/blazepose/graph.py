"""Pruning a TFLite graph to the outputs we read, so unused heads cost nothing."""

from __future__ import annotations

import numpy as np


def prune_to_outputs(model_bytes: bytes, keep_outputs: tuple[int, ...]) -> bytes:
    """A copy of the model whose subgraph computes only the listed outputs (by output position).

    The landmark model also produces a 256×256 segmentation mask and 64×64×39 heatmaps; nothing
    here uses them, and they are almost half of its arithmetic.
    """
    # Here, not with the module: its flatbuffer schema takes a tenth of a second of every start.
    from ai_edge_litert.tools import flatbuffer_utils

    model = flatbuffer_utils.read_model_from_bytearray(bytearray(model_bytes))
    graph = model.subgraphs[0]
    wanted = [int(graph.outputs[i]) for i in keep_outputs]
    producer = {int(t): k for k, op in enumerate(graph.operators) for t in op.outputs}
    needed: set[int] = set()
    pending = list(wanted)
    while pending:
        op_index = producer.get(pending.pop())
        if op_index is None or op_index in needed:
            continue
        needed.add(op_index)
        pending.extend(int(t) for t in graph.operators[op_index].inputs if t >= 0)
    graph.operators = [op for k, op in enumerate(graph.operators) if k in needed]
    graph.outputs = np.array(wanted, dtype=np.int32)
    return bytes(flatbuffer_utils.convert_object_to_bytearray(model))
