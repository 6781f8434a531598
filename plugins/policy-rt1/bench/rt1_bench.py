#!/usr/bin/env python3
"""policy-rt1 benchmark, Python side: training samples/s of the plugin's network in PyTorch.

The same network and step as plugins/policy-rt1/src/rt1_net.cc and the plugin's training loop:
each window's uint8 frames gathered from the cached frames, scaled to [-1, 1] with two coordinate
planes; per frame 3x3 stride-2 convolutions, each FiLM-modulated by a mean EmbeddingBag of the
instruction and ReLU; K softmax attention maps (LayerNorm and an MLP of 64 per position, RT-1's
TokenLearner) pool the last map into K tokens; learned
positions; pre-norm causal transformer blocks (a frame's tokens see their frame and earlier
ones); the current frame's tokens averaged into 4 x bins logits; cross-entropy, Adam. Prints one
line: "samples_per_s <value>".
"""
import argparse
import os
import time

import torch
import torch.nn as nn
import torch.nn.functional as F


class Block(nn.Module):
    def __init__(self, dim, heads):
        super().__init__()
        self.norm1 = nn.LayerNorm(dim)
        self.attention = nn.MultiheadAttention(dim, heads)
        self.norm2 = nn.LayerNorm(dim)
        self.up = nn.Linear(dim, 4 * dim)
        self.down = nn.Linear(4 * dim, dim)

    def forward(self, x, mask):
        h = self.norm1(x)
        y = x + self.attention(h, h, h, need_weights=False, attn_mask=mask)[0]
        return y + self.down(F.gelu(self.up(self.norm2(y))))


class Rt1Net(nn.Module):
    def __init__(self, a):
        super().__init__()
        self.a = a
        self.bag = nn.EmbeddingBag(a.vocab, a.embedding_dim, mode="mean", padding_idx=0)
        channels = [int(c) for c in a.channels.split(",")]
        self.convs, self.films, c_in = nn.ModuleList(), nn.ModuleList(), 5
        for c in channels:
            self.convs.append(nn.Conv2d(c_in, c, 3, stride=2, padding=1))
            self.films.append(nn.Linear(a.embedding_dim, 2 * c))
            nn.init.zeros_(self.films[-1].weight)  # every FiLM starts as the identity, as in the plugin
            nn.init.zeros_(self.films[-1].bias)
            c_in = c
        self.token_norm = nn.LayerNorm(c_in)
        self.token_hidden = nn.Linear(c_in, 64)
        self.token_maps = nn.Linear(64, a.tokens)
        self.token_proj = nn.Linear(c_in, a.model_dim)
        length = a.history * a.tokens
        self.position = nn.Parameter(torch.randn(length, a.model_dim) * 0.02)
        self.blocks = nn.ModuleList([Block(a.model_dim, a.heads) for _ in range(a.layers)])
        self.final_norm = nn.LayerNorm(a.model_dim)
        self.head = nn.Linear(a.model_dim, 4 * a.bins)
        frame = torch.arange(length) // a.tokens
        self.register_buffer("mask", torch.zeros(length, length).masked_fill(frame[None, :] > frame[:, None], float("-inf")))

    def forward(self, frames, emb):
        a = self.a
        b, t = frames.shape[:2]
        h, w = frames.shape[3], frames.shape[4]
        x = frames.reshape(b * t, 3, h, w).float().mul(2.0 / 255.0).sub(1.0)
        ys = torch.linspace(-1, 1, h).view(1, 1, h, 1).expand(b * t, 1, h, w)
        xs = torch.linspace(-1, 1, w).view(1, 1, 1, w).expand(b * t, 1, h, w)
        x = torch.cat([x, xs, ys], 1)
        e = emb[:, None, :].expand(b, t, emb.shape[1]).reshape(b * t, -1)
        for conv, film in zip(self.convs, self.films):
            x = conv(x)
            gamma, beta = film(e)[:, :, None, None].chunk(2, 1)
            x = torch.relu(x * (1 + gamma) + beta)
        cells = x.flatten(2).transpose(1, 2)
        maps = self.token_maps(F.gelu(self.token_hidden(self.token_norm(cells)))).transpose(1, 2).softmax(-1)
        tokens = torch.bmm(maps, cells)
        seq = self.token_proj(tokens).reshape(b, t * a.tokens, a.model_dim)
        seq = (seq + self.position[: t * a.tokens]).transpose(0, 1)
        for block in self.blocks:
            seq = block(seq, self.mask)
        seq = self.final_norm(seq)
        return self.head(seq[-a.tokens:].mean(0))


def main():
    ap = argparse.ArgumentParser()
    for name, default in [("image", 64), ("history", 6), ("tokens", 8), ("bins", 256), ("embedding-dim", 32),
                          ("model-dim", 64), ("layers", 2), ("heads", 4), ("vocab", 40), ("instructions", 11),
                          ("words", 5), ("frames", 512), ("episode-length", 32), ("batch", 32), ("warmup", 3), ("steps", 30), ("threads", 1)]:
        ap.add_argument("--" + name, type=int, default=default)
    ap.add_argument("--channels", default="16,32,64")
    a = ap.parse_args()

    torch.set_num_threads(a.threads)
    torch.set_num_interop_threads(a.threads)
    torch.manual_seed(0)
    net = Rt1Net(a)
    opt = torch.optim.Adam(net.parameters(), lr=3e-4)
    # the same synthetic data as the C++ side: cached frames, each window's rows of them
    # (oldest first, an episode's first frame repeated before its start), actions, instructions
    frames = torch.randint(0, 256, (a.frames, 3, a.image, a.image)).to(torch.uint8)
    history = torch.tensor([max(w // a.episode_length * a.episode_length, w - k)
                            for w in range(a.frames) for k in range(a.history - 1, -1, -1)]).view(a.frames, a.history)
    actions = torch.rand(a.frames, 4) * 2 - 1
    rows = torch.randint(0, a.instructions, (a.frames,))
    ids = torch.randint(1, a.vocab, (a.instructions * a.words,))
    offsets = torch.arange(0, a.instructions * a.words, a.words)
    order = torch.randperm(a.frames)

    def step(i):
        start = (i * a.batch) % (a.frames - a.batch + 1)
        idx = order[start:start + a.batch]
        x = frames.index_select(0, history.index_select(0, idx).reshape(-1)).view(a.batch, a.history, 3, a.image, a.image)
        emb = net.bag(ids, offsets).index_select(0, rows.index_select(0, idx))
        target = torch.round((actions.index_select(0, idx).clamp(-1, 1) + 1) * 0.5 * (a.bins - 1)).long().reshape(-1)
        loss = F.cross_entropy(net(x, emb).reshape(-1, a.bins), target)
        opt.zero_grad()
        loss.backward()
        opt.step()
        return loss.item()

    net.train()
    for i in range(a.warmup):
        step(i)
    t0 = time.perf_counter()
    for i in range(a.steps):
        step(i)
    seconds = time.perf_counter() - t0
    print(f"samples_per_s {a.steps * a.batch / seconds:.1f}")
    print(f"torch {torch.__version__} threads {torch.get_num_threads()} OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', '')}")


if __name__ == "__main__":
    main()
