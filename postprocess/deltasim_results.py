"""Load a deltasim HDF5 result into numpy arrays by name.

Uses Debian's python3-h5py and numpy; run with /usr/bin/python3.
"""
from dataclasses import dataclass, field

import h5py
import numpy as np


def _text(value):
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.ndarray):
        return [_text(v) for v in value]
    return value


@dataclass
class Signal:
    """One dataset: values (N or N x k) with column names and units."""
    name: str
    values: np.ndarray
    columns: list = field(default_factory=list)
    units: list = field(default_factory=list)

    def column(self, name):
        return self.values[:, self.columns.index(name)]


@dataclass
class Run:
    path: str
    attrs: dict
    time: np.ndarray
    signals: dict
    solver: dict

    @property
    def complete(self):
        return self.attrs.get("status") == "complete"

    @property
    def label(self):
        return f"{self.attrs.get('case_name', '?')} ({self.attrs.get('variant', '?')}, {self.attrs.get('formulation', '?')})"

    def __getitem__(self, name):
        return self.signals[name]


def load(path):
    """Read every dataset of a run; keys are paths without the leading slash ('state/q')."""
    signals = {}
    with h5py.File(path, "r") as f:
        attrs = {k: _text(v) for k, v in f.attrs.items()}
        solver = {k: _text(v) for k, v in f["solver"].attrs.items()} if "solver" in f else {}

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                columns = _text(obj.attrs.get("columns", np.array([])))
                units = _text(obj.attrs.get("units", np.array([])))
                signals[name] = Signal(name, obj[()], list(columns), list(units))

        f.visititems(visit)
    return Run(path, attrs, signals["time"].values, signals, solver)
