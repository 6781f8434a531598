#!/usr/bin/env python3
"""policy-bc benchmark, Python side: training samples/s of the plugin's network in PyTorch.

The same network as plugins/policy-bc/src/bc_net.cc: a mean EmbeddingBag over the instruction's
words concatenated with the 39-D state, Linear+ReLU per hidden size, a linear head; Adam,
MSE (or cross-entropy over bins). Prints one line: "samples_per_s <value>".
"""
import argparse
import os
import time

import torch
import torch.nn.functional as F


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--hidden", default="256,256")
    ap.add_argument("--embedding-dim", type=int, default=32)
    ap.add_argument("--vocab", type=int, default=40)
    ap.add_argument("--instructions", type=int, default=22)
    ap.add_argument("--words", type=int, default=5)
    ap.add_argument("--pairs", type=int, default=20000)
    ap.add_argument("--batch", type=int, default=256)
    ap.add_argument("--bins", type=int, default=0)
    ap.add_argument("--warmup", type=int, default=20)
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()

    torch.set_num_threads(a.threads)
    torch.set_num_interop_threads(a.threads)
    torch.manual_seed(0)
    hidden = [int(h) for h in a.hidden.split(",")]
    state_dim, action_dim = 39, 4
    outputs = action_dim * a.bins if a.bins else action_dim

    bag = torch.nn.EmbeddingBag(a.vocab, a.embedding_dim, mode="mean", padding_idx=0)
    layers, width = [], state_dim + a.embedding_dim
    for h in hidden:
        layers += [torch.nn.Linear(width, h), torch.nn.ReLU()]
        width = h
    layers.append(torch.nn.Linear(width, outputs))
    mlp = torch.nn.Sequential(*layers)
    opt = torch.optim.Adam(list(bag.parameters()) + list(mlp.parameters()), lr=1e-3)

    # the same synthetic data as the C++ side: random states, actions, instruction rows
    states = torch.randn(a.pairs, state_dim)
    actions = torch.rand(a.pairs, action_dim) * 2 - 1
    rows = torch.randint(0, a.instructions, (a.pairs,))
    ids = torch.randint(1, a.vocab, (a.instructions * a.words,))
    offsets = torch.arange(0, a.instructions * a.words, a.words)

    def step(idx):
        emb = bag(ids, offsets).index_select(0, rows.index_select(0, idx))
        out = mlp(torch.cat([states.index_select(0, idx), emb], 1))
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
