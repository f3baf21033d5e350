"""A thin LiteRT interpreter wrapper: one float32 image in, named outputs back."""

from __future__ import annotations

import numpy as np
from ai_edge_litert.interpreter import Interpreter


class TfliteModel:
    def __init__(self, model_bytes: bytes, num_threads: int) -> None:
        self._interpreter = Interpreter(model_content=model_bytes, num_threads=num_threads)
        self._interpreter.allocate_tensors()
        self._input = self._interpreter.get_input_details()[0]["index"]
        self._outputs = [d["index"] for d in self._interpreter.get_output_details()]
        self.input_size = int(self._interpreter.get_input_details()[0]["shape"][1])

    def run(self, tensor: np.ndarray) -> list[np.ndarray]:
        self._interpreter.set_tensor(self._input, tensor[None].astype(np.float32, copy=False))
        self._interpreter.invoke()
        return [self._interpreter.get_tensor(i)[0] for i in self._outputs]
