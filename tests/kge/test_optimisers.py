"""The tables' optimisers compute bit for bit what torch's fused ones do, and import no dynamo."""

from __future__ import annotations

import subprocess
import sys

import pytest
import torch

from bt_robot.kge.config import OPTIMISERS
from bt_robot.kge.optimisers import REGISTRY, make_optimiser


def _tables(seed: int) -> list[torch.nn.Parameter]:
    g = torch.Generator().manual_seed(seed)
    return [torch.nn.Parameter(torch.randn(n, 6, generator=g)) for n in (9, 4, 0)]


@pytest.mark.parametrize("name", sorted(REGISTRY))
def test_same_steps_and_state_as_torch_fused(name: str) -> None:
    ours, theirs = _tables(0), _tables(0)
    opt = make_optimiser(name, ours, 0.1)
    ref = {"adagrad": torch.optim.Adagrad, "adam": torch.optim.Adam}[name](theirs, lr=0.1, fused=True)
    g = torch.Generator().manual_seed(1)
    for k in range(5):
        grads = [torch.randn(p.shape, generator=g) for p in ours]
        for p, q, d in zip(ours, theirs, grads):
            p.grad, q.grad = d.clone(), d.clone()
        if k == 2:  # a table without a gradient is left alone, as torch does
            ours[1].grad = theirs[1].grad = None
        opt.step()
        ref.step()
    assert all(torch.equal(p, q) for p, q in zip(ours, theirs))
    mine, torchs = opt.state_dict(), ref.state_dict()
    assert mine["state"].keys() == torchs["state"].keys()
    for i, st in torchs["state"].items():
        assert st.keys() == mine["state"][i].keys() and all(torch.equal(st[k], mine["state"][i][k]) for k in st)
    back = make_optimiser(name, _tables(5), 0.1)
    back.load_state_dict(torchs)  # a checkpoint written by torch.optim loads
    assert all(torch.equal(back.state_dict()["state"][i][k], v) for i, st in torchs["state"].items()
               for k, v in st.items())


def test_names_are_the_configs() -> None:
    assert tuple(sorted(REGISTRY)) == tuple(sorted(OPTIMISERS))


def test_creating_and_stepping_imports_no_dynamo() -> None:
    code = ("import sys, torch\nfrom bt_robot.kge.optimisers import make_optimiser\n"
            "p = [torch.nn.Parameter(torch.zeros(3, 2))]\nfor n in ('adagrad', 'adam'):\n"
            "    o = make_optimiser(n, p, 0.1); p[0].grad = torch.ones(3, 2); o.step(); o.load_state_dict(o.state_dict())\n"
            "print('torch._dynamo' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"
