#!/usr/bin/env python3
"""The project's PyTorch reference: SPP-Net (the paper's Table 1) in plain PyTorch, timed on the CPU (or a GPU).

`sppnet bench train` and `sppnet bench infer` run this script in the same run as their own measurement and report
the ratio, since absolute times drift between machines while the ratio on one machine does not. It is what a user
would otherwise write, so the comparison is with the obvious alternative, not with a strawman.

Needs Debian's PyTorch (`apt-get install -y python3-torch`) and runs with the system interpreter:

    /usr/bin/python3 scripts/torch_reference.py --grid 16 --batch 300 --threads 2

`--device cuda` times it on PyTorch's first CUDA device instead (waiting for the device before each clock
reading), the peer of the engine on a GPU. It prints one JSON object on one line with the keys
    peer ("pytorch-cpu" or "pytorch-cuda"), device (the processor's or the GPU's name), torch, threads, grid, batch,
    scale, params, step_ms, samples_per_s, infer_ms_per_image
(step_ms: median training step; infer_ms_per_image: median forward pass of one view in eval mode).

The network, channels-last like the project's engine (a batch of B views on a G x G grid is a (B*G*G) x 133
matrix, so each 1x1 convolution is a Linear layer applied to every cell):
    three branches of four 1x1 layers, each Linear -> ReLU -> BatchNorm:
        level 0: 128 256 256 512, max-pooled over the whole grid   (1 x 1 cells)
        level 1: 128 128 128 128, max-pooled into 2 x 2 cells
        level 2: 128  64  64  32, max-pooled into 4 x 4 cells
    the pooled features (512 + 4*128 + 16*32 = 1536) -> FC 1024 -> ReLU -> dropout 0.5 -> FC 1024 -> ReLU -> dropout
    two heads: FC 40 -> ReLU -> FC 3 (position) and FC 40 -> ReLU -> FC 4 (rotation quaternion)
    loss with learnt weights (Kendall et al.): exp(-s_t)*L_t + s_t + exp(-s_q)*L_q + s_q, s_t = 0, s_q = -3 at start
`--scale` multiplies every channel count except the inputs and the heads' outputs (bench passes sqrt(width), so
the parameter count grows about like `--width`); at scale 1 the network has 3,055,569 parameters.
"""
import argparse
import json
import platform
import time

import torch
from torch import nn
from torch.nn import functional as F

INPUT_CHANNELS = 133  # descriptor (128), position inside the cell (2), sin/cos of orientation, log scale
BRANCH_WIDTHS = ((128, 256, 256, 512), (128, 128, 128, 128), (128, 64, 64, 32))
FC_WIDTH = 1024
HEAD_HIDDEN = 40
DROPOUT = 0.5


def scaled(channels, scale):
    return max(1, int(round(channels * scale)))


class CellBranch(nn.Module):
    """Four 1x1 convolutions over the cells of every view (Linear -> ReLU -> BatchNorm), then a max-pool of the
    G x G grid into `cells_per_side`^2 cells."""

    def __init__(self, widths, cells_per_side):
        super().__init__()
        self.cells_per_side = cells_per_side
        self.linears = nn.ModuleList()
        self.norms = nn.ModuleList()
        previous = INPUT_CHANNELS
        for w in widths:
            self.linears.append(nn.Linear(previous, w))
            self.norms.append(nn.BatchNorm1d(w))
            previous = w
        self.out_channels = previous

    def forward(self, cells, views, grid):
        y = cells
        for linear, norm in zip(self.linears, self.norms):
            y = norm(F.relu(linear(y)))
        # (views*grid*grid, C) -> (views, C, grid, grid) for the pooling window of grid / cells_per_side
        y = y.reshape(views, grid, grid, self.out_channels).permute(0, 3, 1, 2)
        window = grid // self.cells_per_side
        return F.max_pool2d(y, kernel_size=window, stride=window).flatten(1)


class PoseHead(nn.Module):
    def __init__(self, inputs, outputs):
        super().__init__()
        self.hidden = nn.Linear(inputs, HEAD_HIDDEN)
        self.out = nn.Linear(HEAD_HIDDEN, outputs)

    def forward(self, h):
        return self.out(F.relu(self.hidden(h)))


class SppNet(nn.Module):
    def __init__(self, grid, scale=1.0):
        super().__init__()
        self.grid = grid
        self.levels = nn.ModuleList(
            CellBranch([scaled(w, scale) for w in widths], 1 << level)
            for level, widths in enumerate(BRANCH_WIDTHS))
        pooled = sum(b.out_channels * b.cells_per_side ** 2 for b in self.levels)
        fc = scaled(FC_WIDTH, scale)
        self.fc1 = nn.Linear(pooled, fc)
        self.fc2 = nn.Linear(fc, fc)
        self.position = PoseHead(fc, 3)
        self.rotation = PoseHead(fc, 4)
        # Learnt homoscedastic weights of the two loss terms, initial values as in the paper's training.
        self.s_t = nn.Parameter(torch.tensor(0.0))
        self.s_q = nn.Parameter(torch.tensor(-3.0))

    def forward(self, cells, views):
        features = torch.cat([b(cells, views, self.grid) for b in self.levels], dim=1)
        h = F.dropout(F.relu(self.fc1(features)), DROPOUT, self.training)
        h = F.dropout(F.relu(self.fc2(h)), DROPOUT, self.training)
        return self.position(h), self.rotation(h)

    def loss(self, t, q, t_true, q_true):
        position_term = torch.linalg.vector_norm(t - t_true, dim=1).mean()
        rotation_term = torch.linalg.vector_norm(q_true - F.normalize(q, dim=1), dim=1).mean()
        return (torch.exp(-self.s_t) * position_term + self.s_t
                + torch.exp(-self.s_q) * rotation_term + self.s_q)


def median(values):
    ordered = sorted(values)
    return ordered[len(ordered) // 2]


def seconds_of(fn, device):
    """Wall seconds of fn(); on a GPU from an idle device to the end of the work fn queued."""
    def wait():
        if device.type == "cuda":
            torch.cuda.synchronize(device)
    wait()
    start = time.perf_counter()
    fn()
    wait()
    return time.perf_counter() - start


def time_training(model, grid, batch, steps, device):
    """Median seconds of one Adam step over a fixed random batch, after one warm-up step."""
    cells = torch.randn(batch * grid * grid, INPUT_CHANNELS, device=device)
    t_true = torch.randn(batch, 3, device=device)
    q_true = F.normalize(torch.randn(batch, 4, device=device), dim=1)
    optimiser = torch.optim.Adam(model.parameters(), lr=1e-3, weight_decay=1e-5)
    model.train()

    def step():
        t, q = model(cells, batch)
        loss = model.loss(t, q, t_true, q_true)
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()

    step()
    return median([seconds_of(step, device) for _ in range(steps)])


def time_inference(model, grid, device, repeats=20):
    """Median seconds of one view's forward pass in eval mode (batch-norm statistics, no dropout)."""
    cells = torch.randn(grid * grid, INPUT_CHANNELS, device=device)
    model.eval()
    with torch.no_grad():
        model(cells, 1)
        return median([seconds_of(lambda: model(cells, 1), device) for _ in range(repeats)])


def parse_options():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--grid", type=int, default=16, help="grid cells per side (16 indoor, 32 outdoor)")
    p.add_argument("--batch", type=int, default=300, help="views per training step")
    p.add_argument("--threads", type=int, default=2, help="PyTorch CPU threads")
    p.add_argument("--steps", type=int, default=5, help="timed training steps (the median is reported)")
    p.add_argument("--scale", type=float, default=1.0, help="channel multiplier (sqrt of sppnet's --width)")
    p.add_argument("--device", choices=("cpu", "cuda"), default="cpu", help="where PyTorch runs the network")
    o = p.parse_args()
    if o.device == "cuda" and not torch.cuda.is_available():
        p.error("--device cuda: this PyTorch (%s) sees no CUDA device" % torch.__version__)
    if o.grid < 4 or o.grid % 4:
        p.error("--grid must be a positive multiple of 4 (the pyramid pools into 4 x 4 cells)")
    if o.batch < 2:
        p.error("--batch must be at least 2 (batch normalisation needs two views)")
    if o.threads < 1 or o.steps < 1 or not o.scale > 0:
        p.error("--threads and --steps must be at least 1 and --scale positive")
    return o


def main():
    o = parse_options()
    torch.manual_seed(0)
    torch.set_num_threads(o.threads)
    device = torch.device(o.device)
    model = SppNet(o.grid, o.scale).to(device)
    step_s = time_training(model, o.grid, o.batch, o.steps, device)
    infer_s = time_inference(model, o.grid, device)
    print(json.dumps({
        "peer": "pytorch-" + o.device,
        "device": torch.cuda.get_device_name(device) if o.device == "cuda" else platform.processor() or "cpu",
        "torch": torch.__version__,
        "threads": o.threads,
        "grid": o.grid,
        "batch": o.batch,
        "scale": o.scale,
        "params": sum(p.numel() for p in model.parameters()),
        "step_ms": round(step_s * 1e3, 1),
        "samples_per_s": round(o.batch / step_s, 2),
        "infer_ms_per_image": round(infer_s * 1e3, 3),
    }))


if __name__ == "__main__":
    main()
