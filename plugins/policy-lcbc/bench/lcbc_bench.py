#!/usr/bin/env python3
"""policy-lcbc benchmark, Python side: training samples/s of the plugin's network in PyTorch.

The same network as plugins/policy-lcbc/src/lcbc_net.cc: the uint8 frame scaled to [-1, 1]
with two coordinate planes, 3x3 stride-2 convolutions (16, 32, 64 channels, ReLU) and a 1x1 projection to 64, whose cells
are tokens with learned positions; learned word embeddings with positions; a learned action
token; a 2-layer transformer encoder (d 64, 4 heads, ff 128, no dropout, [T, B, D]) with the
padding masked; LayerNorm and a linear head on the action token; Adam, MSE (or cross-entropy
over bins). Prints one line: "samples_per_s <value>".
"""
import argparse
import os
import time

import torch
import torch.nn.functional as F


class Lcbc(torch.nn.Module):
    def __init__(self, image, vocab, bins, d=64, layers=2, heads=4, ff=128, channels=(16, 32, 64), max_words=16):
        super().__init__()
        convs, c, side = [], 5, image
        for k in channels:
            convs += [torch.nn.Conv2d(c, k, 3, stride=2, padding=1), torch.nn.ReLU()]
            c, side = k, (side - 1) // 2 + 1
        convs.append(torch.nn.Conv2d(c, d, 1))
        self.cnn = torch.nn.Sequential(*convs)
        self.cell_position = torch.nn.Parameter(torch.randn(side * side, d) * 0.02)
        self.action_token = torch.nn.Parameter(torch.randn(1, 1, d) * 0.02)
        self.words = torch.nn.Embedding(vocab, d, padding_idx=0)
        self.word_position = torch.nn.Parameter(torch.randn(max_words, d) * 0.02)
        layer = torch.nn.TransformerEncoderLayer(d, heads, dim_feedforward=ff, dropout=0.0)
        self.fusion = torch.nn.TransformerEncoder(layer, layers, enable_nested_tensor=False)
        self.head_norm = torch.nn.LayerNorm(d)
        self.head = torch.nn.Linear(d, 4 * bins if bins else 4)
        self.d = d

    def encode(self, ids):
        return self.words(ids) + self.word_position[: ids.size(1)].unsqueeze(0), ids.eq(0)

    def forward(self, images, embeddings, padding):
        b = images.size(0)
        s = images.size(2)
        ramp = torch.linspace(-1.0, 1.0, s)
        coords = torch.stack([ramp.view(1, s).expand(s, s), ramp.view(s, 1).expand(s, s)]).unsqueeze(0).expand(b, 2, s, s)
        x = torch.cat([images.float().mul(2.0 / 255.0).sub(1.0), coords], 1)
        cells = self.cnn(x).flatten(2).transpose(1, 2) + self.cell_position.unsqueeze(0)
        tokens = torch.cat([self.action_token.expand(b, 1, self.d), cells, embeddings], 1)
        keep = torch.zeros(b, 1 + cells.size(1), dtype=torch.bool)
        fused = self.fusion(tokens.transpose(0, 1), src_key_padding_mask=torch.cat([keep, padding], 1))
        return self.head(self.head_norm(fused[0]))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--image", type=int, default=64)
    ap.add_argument("--vocab", type=int, default=40)
    ap.add_argument("--instructions", type=int, default=22)
    ap.add_argument("--words", type=int, default=6)
    ap.add_argument("--pairs", type=int, default=2048)
    ap.add_argument("--batch", type=int, default=64)
    ap.add_argument("--bins", type=int, default=0)
    ap.add_argument("--warmup", type=int, default=5)
    ap.add_argument("--steps", type=int, default=60)
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()

    torch.set_num_threads(a.threads)
    torch.set_num_interop_threads(a.threads)
    torch.manual_seed(0)
    net = Lcbc(a.image, a.vocab, a.bins)
    net.train()
    opt = torch.optim.Adam(net.parameters(), lr=5e-4)

    # the same synthetic data as the C++ side: random frames, actions, instruction rows
    images = torch.randint(0, 256, (a.pairs, 3, a.image, a.image)).to(torch.uint8)
    actions = torch.rand(a.pairs, 4) * 2 - 1
    rows = torch.randint(0, a.instructions, (a.pairs,))
    ids = torch.randint(1, a.vocab, (a.instructions, a.words))

    def step(idx):
        emb, pad = net.encode(ids)
        out = net(images.index_select(0, idx), emb.index_select(0, rows.index_select(0, idx)),
                  pad.index_select(0, rows.index_select(0, idx)))
        if a.bins:
            target = torch.round((actions.index_select(0, idx) + 1) * 0.5 * (a.bins - 1)).long().reshape(-1)
            loss = F.cross_entropy(out.reshape(-1, a.bins), target)
        else:
            loss = F.mse_loss(out, actions.index_select(0, idx))
        opt.zero_grad()
        loss.backward()
        opt.step()
        return loss.item()

    order = torch.randperm(a.pairs)

    def batch(i):
        start = (i * a.batch) % (a.pairs - a.batch + 1)
        return order[start:start + a.batch]

    for i in range(a.warmup):
        step(batch(i))
    t0 = time.perf_counter()
    for i in range(a.steps):
        step(batch(i))
    seconds = time.perf_counter() - t0
    print(f"samples_per_s {a.steps * a.batch / seconds:.1f}")
    print(f"torch {torch.__version__} threads {torch.get_num_threads()} OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', '')}")


if __name__ == "__main__":
    main()
