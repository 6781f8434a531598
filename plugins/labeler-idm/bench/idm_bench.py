#!/usr/bin/env python3
"""labeler-idm benchmark, Python side: training samples/s (windows/s) of the plugin's network in PyTorch.

The same network as plugins/labeler-idm/src/idm_model.cc: per frame, the uint8 edge map scaled
to [0, 1], convolutions 5x5 then 3x3 (16, 32, 32 channels, ReLU, padding k // 2, stride 2; the
keypoint encoder's last one stride 1), then either flattened and a linear layer or a spatial
soft-argmax (per channel expected x, y and mean activation, projected), to 64, LayerNorm; a
learned position per frame; a 1-layer bidirectional transformer encoder (d 64, 4 heads, ff 128,
dropout 0.1, [W, B, D]) with the padding masked; per transition an MLP on [before, after,
after - before] (logits over bins per action dimension, or one value), per frame a linear state
head. Loss: cross-entropy (or MSE) per valid (transition, dimension) plus the masked state MSE;
AdamW, gradient norm clipped at 1. Prints "samples_per_s <value>" and "parameters <count>".
"""
import argparse
import os
import time

import torch
import torch.nn.functional as F


class Idm(torch.nn.Module):
    def __init__(self, image, encoder, bins, actions=4, states=39, window=6, d=64, layers=1, heads=4, ff=128,
                 dropout=0.1, channels=(16, 32, 32)):
        super().__init__()
        self.keypoints = encoder == "keypoints"
        convs, c, side = [], 1, image
        for i, k in enumerate(channels):
            kernel = 5 if i == 0 else 3
            stride = 1 if self.keypoints and i + 1 == len(channels) else 2
            convs += [torch.nn.Conv2d(c, k, kernel, stride=stride, padding=kernel // 2), torch.nn.ReLU()]
            c = k
            if stride == 2:
                side = (side - 1) // 2 + 1
        if self.keypoints:
            self.register_buffer("grid_x", torch.linspace(-1, 1, side).repeat(side))
            self.register_buffer("grid_y", torch.linspace(-1, 1, side).repeat_interleave(side))
            self.temperature = torch.nn.Parameter(torch.ones(1))
            self.project = torch.nn.Linear(3 * c, d)
        else:
            convs += [torch.nn.Flatten(), torch.nn.Linear(c * side * side, d)]
        self.encoder = torch.nn.Sequential(*convs)
        self.embed_norm = torch.nn.LayerNorm(d)
        self.position = torch.nn.Parameter(torch.randn(window, d) * 0.02)
        layer = torch.nn.TransformerEncoderLayer(d, heads, dim_feedforward=ff, dropout=dropout)
        self.temporal = torch.nn.TransformerEncoder(layer, layers, enable_nested_tensor=False)
        self.action_head = torch.nn.Sequential(torch.nn.Linear(3 * d, d), torch.nn.ReLU(),
                                               torch.nn.Linear(d, actions * bins if bins else actions))
        self.state_head = torch.nn.Linear(d, states)
        self.d, self.bins, self.actions = d, bins, actions

    def embed(self, maps):
        x = self.encoder(maps)
        if self.keypoints:
            features = x.flatten(2)
            attention = torch.softmax(features / self.temperature.clamp_min(1e-2), -1)
            ex, ey = (attention * self.grid_x).sum(-1), (attention * self.grid_y).sum(-1)
            x = self.project(torch.cat([ex, ey, features.mean(-1)], 1))
        return self.embed_norm(x)

    def predict(self, embeddings, padding):
        b, w = embeddings.size(0), embeddings.size(1)
        x = (embeddings + self.position[:w].unsqueeze(0)).transpose(0, 1)
        x = self.temporal(x, src_key_padding_mask=padding).transpose(0, 1)
        before, after = x[:, : w - 1], x[:, 1:]
        actions = self.action_head(torch.cat([before, after, after - before], 2))
        if self.bins:
            actions = actions.view(b, w - 1, self.actions, self.bins)
        return actions, self.state_head(x)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--image", type=int, default=64)
    ap.add_argument("--encoder", choices=("flatten", "keypoints"), default="flatten")
    ap.add_argument("--windows", type=int, default=512)
    ap.add_argument("--batch", type=int, default=32)
    ap.add_argument("--bins", type=int, default=3)
    ap.add_argument("--warmup", type=int, default=5)
    ap.add_argument("--steps", type=int, default=40)
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()

    torch.set_num_threads(a.threads)
    torch.set_num_interop_threads(a.threads)
    torch.manual_seed(0)
    window, actions, states, d = 6, 4, 39, 64
    net = Idm(a.image, a.encoder, a.bins, actions, states, window, d)
    net.train()
    opt = torch.optim.AdamW(net.parameters(), lr=1e-3, weight_decay=1e-4)

    # the same synthetic data as the C++ side: random 0/255 edge maps, targets and states, all valid
    maps = (torch.randint(0, 2, (a.windows, window, 1, a.image, a.image)) * 255).to(torch.uint8)
    if a.bins:
        targets = torch.randint(0, a.bins, (a.windows, window - 1, actions))
    else:
        targets = torch.rand(a.windows, window - 1, actions) * 2 - 1
    state_targets = torch.randn(a.windows, window, states)
    padding = torch.zeros(a.batch, window, dtype=torch.bool)
    action_valid = torch.ones(a.batch, window - 1, dtype=torch.bool)
    state_valid = torch.ones(a.batch, window, dtype=torch.bool)

    def step(idx):
        b = idx.numel()
        x = maps.index_select(0, idx).view(b * window, 1, a.image, a.image).float().div_(255.0)
        out_actions, out_states = net.predict(net.embed(x).view(b, window, d), padding)
        valid = action_valid.unsqueeze(-1).expand(b, window - 1, actions).reshape(-1).float()
        count = valid.sum().clamp_min(1)
        target = targets.index_select(0, idx).reshape(-1)
        if a.bins:
            ce = F.cross_entropy(out_actions.reshape(-1, a.bins), target, reduction="none")
            loss = (ce * valid).sum() / count
        else:
            diff = out_actions.reshape(-1) - target
            loss = (diff * diff * valid).sum() / count
        sv = state_valid.unsqueeze(-1).float()
        diff = out_states - state_targets.index_select(0, idx)
        loss = loss + 1.0 * (diff * diff * sv).sum() / (sv.sum() * states).clamp_min(1)
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(net.parameters(), 1.0)
        opt.step()
        return loss.item()

    order = torch.randperm(a.windows)

    def batch(i):
        start = (i * a.batch) % (a.windows - a.batch + 1)
        return order[start:start + a.batch]

    for i in range(a.warmup):
        step(batch(i))
    t0 = time.perf_counter()
    for i in range(a.steps):
        step(batch(i))
    seconds = time.perf_counter() - t0
    print(f"samples_per_s {a.steps * a.batch / seconds:.1f}")
    print(f"parameters {sum(p.numel() for p in net.parameters())}")
    print(f"torch {torch.__version__} threads {torch.get_num_threads()} OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', '')}")


if __name__ == "__main__":
    main()
