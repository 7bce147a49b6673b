#!/usr/bin/env python3
"""Writes tests/net/fixtures/network_fixture.json: one training step of the project's PyTorch SPP-Net
(scripts/torch_reference.py) on a fixed tiny batch with fixed weights, in float64, so that a machine without
PyTorch can check the engine and its double-precision reference against PyTorch (ctest
NetworkMatchesReference.AgainstLivePyTorch runs it afresh where PyTorch is installed).

Needs Debian's PyTorch (`apt-get install -y python3-torch`):

    /usr/bin/python3 scripts/make_network_fixture.py [-o tests/net/fixtures/network_fixture.json]

The JSON holds the configuration, the loss and its two terms, the pose outputs (views x 3 and views x 4, row-major)
and the L2 norm of every parameter group's gradient, named as the engine names them (conv<branch>/<depth>.weight,
.bias, .gamma, .beta; fc6, fc7, fc8_t, fc8_q, pose_t, pose_q .weight and .bias; s_t, s_q).

Weights and input come from a formula tests/net/network_fixture.h computes the same way (see there):
    value(n, salt) = hash32(n xor hash32(salt + 1)) / 2^31 - 1, hash32 = lowbias32
    W[o][i] = value(o*in + i, 4*li) / sqrt(in), b[o] = value(o, 4*li + 1) / sqrt(in),
    gamma[o] = 1 + value(o, 4*li + 2) / 4, beta[o] = value(o, 4*li + 3) / 4, s_t = 1/4, s_q = -5/2,
with li the layer's index in the engine's order (conv0/1..conv0/4, conv1/*, conv2/*, fc6, fc7, fc8_t, fc8_q,
pose_t, pose_q). Mapping of the two layouts:
  - the engine's width w is PyTorch's --scale sqrt(w) (0.0625 -> 0.25: every channel count exact);
  - 1x1 layers are Linear over cells in both (channels-last rows, view-major, row = v*G*G + y*G + x);
  - fc6's input: the engine lays each pyramid level out as bin*channels + channel, PyTorch's flatten of
    (view, channel, bin y, bin x) as channel*bins + bin; the formula indexes PyTorch's columns and the engine
    permutes (norms do not depend on the order);
  - the batch is rounded to float32 (the engine's input type) and computed with in float64; the weights stay
    float64 (the C++ test rounds them itself where it runs the float32 engine);
  - batch norm in training mode (batch statistics, biased variance, eps 1e-5) on both sides;
  - dropout off: PyTorch's masks are not the engine's counter-based ones (the engine's own dropout is checked
    against its double reference instead).
"""
import argparse
import json
import math
import os
import sys

import torch
from torch.nn import functional as F

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import torch_reference  # noqa: E402  (the project's PyTorch SPP-Net, beside this script)

GRID = 16
WIDTH = 0.0625
VIEWS = 3
FILL = [0.6, 0.15, 1.0]  # per view: a usual fill, a nearly empty view, a full one
MASK = 0xFFFFFFFF


def hash32(x):
    """lowbias32, as net/reference/dropout.h."""
    x &= MASK
    x ^= x >> 16
    x = (x * 0x7FEB352D) & MASK
    x ^= x >> 15
    x = (x * 0x846CA68B) & MASK
    x ^= x >> 16
    return x


def value(n, salt):
    return hash32((n & MASK) ^ hash32(salt + 1)) / 2147483648.0 - 1.0


def tensor(shape, fn):
    """A float64 tensor whose flat element k is fn(k)."""
    count = math.prod(shape)
    return torch.tensor([fn(k) for k in range(count)], dtype=torch.float64).reshape(shape)


def engine_layers(model):
    """(name, Linear, BatchNorm or None) in the engine's layer order."""
    layers = []
    for k, branch in enumerate(model.levels):
        for d, (linear, norm) in enumerate(zip(branch.linears, branch.norms)):
            layers.append((f"conv{k}/{d + 1}", linear, norm))
    layers += [("fc6", model.fc1, None), ("fc7", model.fc2, None),
               ("fc8_t", model.position.hidden, None), ("fc8_q", model.rotation.hidden, None),
               ("pose_t", model.position.out, None), ("pose_q", model.rotation.out, None)]
    return layers


def set_parameters(model):
    with torch.no_grad():
        for li, (_, linear, norm) in enumerate(engine_layers(model)):
            out, inputs = linear.weight.shape
            scale = 1.0 / math.sqrt(inputs)
            linear.weight.copy_(tensor((out, inputs), lambda k: value(k, 4 * li) * scale))
            linear.bias.copy_(tensor((out,), lambda k: value(k, 4 * li + 1) * scale))
            if norm is not None:
                norm.weight.copy_(tensor((out,), lambda k: 1 + value(k, 4 * li + 2) / 4))
                norm.bias.copy_(tensor((out,), lambda k: value(k, 4 * li + 3) / 4))
        model.s_t.fill_(0.25)
        model.s_q.fill_(-2.5)


def batch():
    per_view = GRID * GRID
    rows = VIEWS * per_view
    cells = torch.zeros(rows, torch_reference.INPUT_CHANNELS, dtype=torch.float64)
    for r in range(rows):
        if (value(r, 1000) + 1) / 2 < FILL[r // per_view]:
            cells[r] = torch.tensor([(value(133 * r + c, 1001) + 1) / 2 for c in range(133)], dtype=torch.float64)
    t_true = torch.tensor([[2 * value(3 * v + i, 1002) for i in range(3)] for v in range(VIEWS)], dtype=torch.float64)
    q = torch.tensor([[value(4 * v + i, 1003) for i in range(4)] for v in range(VIEWS)], dtype=torch.float64)
    # The engine takes its batch as float32: the same values, rounded once, then computed with in float64.
    as_float32 = lambda x: x.float().double()
    return as_float32(cells), as_float32(t_true), as_float32(q / q.norm(dim=1, keepdim=True))


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    default = os.path.join(here, "..", "tests", "net", "fixtures", "network_fixture.json")
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("-o", "--output", default=default, help="the JSON to write (atomically)")
    o = p.parse_args()

    torch.manual_seed(0)  # every value is set below; this only pins what the constructor draws before
    model = torch_reference.SppNet(GRID, math.sqrt(WIDTH)).double()
    set_parameters(model)
    torch_reference.DROPOUT = 0.0  # the module's forward reads this constant: dropout off (see above)
    model.train()
    cells, t_true, q_true = batch()
    t, q = model(cells, VIEWS)
    loss = model.loss(t, q, t_true, q_true)
    loss.backward()
    t_term = torch.linalg.vector_norm(t - t_true, dim=1).mean()
    q_term = torch.linalg.vector_norm(q_true - F.normalize(q, dim=1), dim=1).mean()

    norms = {}
    for name, linear, norm in engine_layers(model):
        norms[name + ".weight"] = linear.weight.grad.norm().item()
        norms[name + ".bias"] = linear.bias.grad.norm().item()
        if norm is not None:
            norms[name + ".gamma"] = norm.weight.grad.norm().item()
            norms[name + ".beta"] = norm.bias.grad.norm().item()
    norms["s_t"] = abs(model.s_t.grad.item())
    norms["s_q"] = abs(model.s_q.grad.item())

    fixture = {
        "generator": "scripts/make_network_fixture.py",
        "torch": torch.__version__,
        "dtype": "float64",
        "grid": GRID,
        "width": WIDTH,
        "views": VIEWS,
        "fill": FILL,
        "dropout": 0.0,
        "loss": loss.item(),
        "t_term": t_term.item(),
        "q_term": q_term.item(),
        "t": t.detach().flatten().tolist(),
        "q": q.detach().flatten().tolist(),
        "gradient_norms": norms,
    }
    out = os.path.abspath(o.output)
    os.makedirs(os.path.dirname(out), exist_ok=True)
    temp = f"{out}.tmp-{os.getpid()}"
    with open(temp, "w") as f:
        json.dump(fixture, f, indent=1)
        f.write("\n")
    os.replace(temp, out)  # atomic: a fixture already there is never left half-written
    print(f"wrote {out}: loss {fixture['loss']:.12g}, {len(norms)} gradient groups")


if __name__ == "__main__":
    main()
