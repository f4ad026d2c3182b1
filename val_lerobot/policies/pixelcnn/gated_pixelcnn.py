"""Gated conditional PixelCNN over a grid of discrete codes, with cached incremental sampling.

Two stacks per layer (van den Oord et al. 2016, "Conditional Image Generation with PixelCNN
Decoders"): the vertical stack at row i sees only rows < i; the horizontal stack at (i, j)
sees (i, < j) plus the vertical stack at row i. The first layer (mask A) excludes the current
row / pixel; later layers (mask B) include their own position of the previous layer, which is
already causal. Every layer adds a conditioning bias to both stacks before the tanh*sigmoid gate.

Sampling: `sample_naive` runs 144 full passes (the paper's way); `sample` computes each layer's
vertical row once per row and each horizontal position once, from caches of every layer's
inputs, which is exactly the same function at about the cost of one full pass.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import Tensor, nn


def gate(x: Tensor) -> Tensor:
    """tanh(a) * sigmoid(b) of the two halves of the channel axis (dim 1)."""
    a, b = x.chunk(2, dim=1)
    return torch.tanh(a) * torch.sigmoid(b)


class GatedMaskedLayer(nn.Module):
    """One gated layer: vertical conv (p+1, k), horizontal conv (1, p+1), v->h 1x1, h 1x1 out."""

    def __init__(self, channels: int, kernel: int, mask_a: bool, residual: bool):
        super().__init__()
        C, p = channels, kernel // 2
        self.C, self.p, self.mask_a, self.residual = C, p, mask_a, residual
        self.v_conv = nn.Conv2d(C, 2 * C, (p + 1, kernel))  # rows i-p..i, cols j-p..j+p
        self.h_conv = nn.Conv2d(C, 2 * C, (1, p + 1))  # row i, cols j-p..j
        self.v_to_h = nn.Conv2d(2 * C, 2 * C, 1)
        self.h_out = nn.Conv2d(C, C, 1)
        v_mask = torch.ones(1, 1, p + 1, kernel)
        h_mask = torch.ones(1, 1, 1, p + 1)
        if mask_a:  # the first layer must not see the position it predicts
            v_mask[:, :, -1, :] = 0
            h_mask[:, :, :, -1] = 0
        self.register_buffer("v_mask", v_mask, persistent=False)
        self.register_buffer("h_mask", h_mask, persistent=False)

    def forward(self, v_in: Tensor, h_in: Tensor, cond: Tensor) -> tuple[Tensor, Tensor]:
        """v_in, h_in (B, C, H, W); cond (B, 2C, 1, 1) or (B, 2C, H, W) -> (v_out, h_out)."""
        p = self.p
        v = F.conv2d(F.pad(v_in, (p, p, p, 0)), self.v_conv.weight * self.v_mask, self.v_conv.bias)
        h = F.conv2d(F.pad(h_in, (p, 0, 0, 0)), self.h_conv.weight * self.h_mask, self.h_conv.bias)
        h = h + self.v_to_h(v)
        v_out = gate(v + cond)
        h_out = self.h_out(gate(h + cond))
        if self.residual:
            h_out = h_out + h_in
        return v_out, h_out


class ConditionalGatedPixelCNN(nn.Module):
    """p(codes | z_0): codes (B, G, G) int64, z_0 (B, D, G, G) continuous -> logits (B, K, G, G)."""

    def __init__(
        self,
        num_codes: int,
        code_dim: int,
        grid_size: int,
        channels: int = 144,
        num_layers: int = 15,
        first_kernel: int = 7,
        kernel: int = 3,
        head_channels: int = 512,
        conditioning: str = "global",
    ):
        super().__init__()
        self.K, self.G, self.C, self.conditioning = num_codes, grid_size, channels, conditioning
        self.embedding = nn.Embedding(num_codes, channels)
        self.layers = nn.ModuleList(
            GatedMaskedLayer(channels, first_kernel if i == 0 else kernel, mask_a=i == 0, residual=i > 0)
            for i in range(num_layers)
        )
        # Note: one Linear(720, 2C) per layer (stacked), not one shared bias (docs/paper_deviations.md).
        n_cond = num_layers * 2 * channels
        if conditioning == "global":  # Linear(720, 2C) per layer, stacked into one matmul
            self.cond = nn.Linear(code_dim * grid_size * grid_size, n_cond)
        elif conditioning == "spatial":  # 1x1 conv of the (D, G, G) grid per layer
            self.cond = nn.Conv2d(code_dim, n_cond, 1)
        else:
            raise ValueError(f"unknown conditioning '{conditioning}'")
        self.head = nn.Sequential(nn.Conv2d(channels, head_channels, 1), nn.ReLU(), nn.Conv2d(head_channels, num_codes, 1))

    def conditioning_biases(self, z0: Tensor) -> Tensor:
        """z_0 (B, D, G, G) -> (L, B, 2C, 1, 1) global or (L, B, 2C, G, G) spatial biases."""
        B, L = z0.shape[0], len(self.layers)
        if self.conditioning == "global":
            return self.cond(z0.flatten(1)).view(B, L, 2 * self.C, 1, 1).transpose(0, 1)
        return self.cond(z0).view(B, L, 2 * self.C, self.G, self.G).transpose(0, 1)

    def forward(self, codes: Tensor, z0: Tensor) -> Tensor:
        x = self.embedding(codes).permute(0, 3, 1, 2)  # (B, G, G, C) -> (B, C, G, G)
        cond = self.conditioning_biases(z0)
        v, h = x, x
        for layer, c in zip(self.layers, cond):
            v, h = layer(v, h, c)
        return self.head(h)  # (B, K, G, G)

    # ------------------------------------------------------------------ sampling
    @staticmethod
    def _draw(logits: Tensor, temperature: float, generator: torch.Generator | None) -> Tensor:
        probs = torch.softmax(logits.float() / temperature, dim=-1)
        return torch.multinomial(probs, 1, generator=generator).squeeze(1)

    @torch.no_grad()
    def sample_naive(
        self, z0: Tensor, temperature: float = 1.0, generator: torch.Generator | None = None
    ) -> tuple[Tensor, Tensor]:
        """Reference sampler: one full pass per position. Returns (codes (B,G,G), logits (B,G,G,K))."""
        B, G = z0.shape[0], self.G
        codes = torch.zeros(B, G, G, dtype=torch.long, device=z0.device)
        all_logits = torch.zeros(B, G, G, self.K, device=z0.device)
        for i in range(G):
            for j in range(G):
                logits = self.forward(codes, z0)[:, :, i, j]
                all_logits[:, i, j] = logits
                codes[:, i, j] = self._draw(logits, temperature, generator)
        return codes, all_logits

    @torch.no_grad()
    def sample(
        self, z0: Tensor, temperature: float = 1.0, generator: torch.Generator | None = None
    ) -> tuple[Tensor, Tensor]:
        """Cached incremental sampler; same distribution and draws as `sample_naive`.

        Caches, per layer l: `vbuf[l]` its vertical input (B, C, G+p, G+2p) zero-padded,
        `hbuf[l]` its horizontal input (B, G, G+p, C) channel-last, `v2h[l]` the v->h term of
        the current row plus the h bias and conditioning (B, G, 2C).
        Row i: every layer's vertical row from rows < i (all final by then).
        Position (i, j): every layer's horizontal output from (i, j-p..j), then the head.
        """
        B, G, C, dev = z0.shape[0], self.G, self.C, z0.device
        dtype = self.embedding.weight.dtype
        L = len(self.layers)
        cond = self.conditioning_biases(z0)  # (L, B, 2C, 1|G, 1|G)
        cond_cl = cond.permute(0, 1, 3, 4, 2)  # (L, B, 1|G, 1|G, 2C)
        spatial = self.conditioning == "spatial"
        ps = [layer.p for layer in self.layers]
        vbuf = [torch.zeros(B, C, G + p, G + 2 * p, device=dev, dtype=dtype) for p in ps]
        hbuf = [torch.zeros(B, G, G + p, C, device=dev, dtype=dtype) for p in ps]
        # Weights as matrices for the per-position horizontal step.
        h_w, h_b, o_w, o_b, v_w, vh_w, vh_b = [], [], [], [], [], [], []
        for layer in self.layers:
            p = layer.p
            w = layer.h_conv.weight * layer.h_mask  # (2C, C, 1, p+1)
            n = p if layer.mask_a else p + 1  # mask A: current column is zero, skip it
            h_w.append(w[:, :, 0, :n].permute(2, 1, 0).reshape(n * C, 2 * C))  # rows ordered (kw, c)
            h_b.append(layer.h_conv.bias)
            o_w.append(layer.h_out.weight[:, :, 0, 0].t())  # (C, C)
            o_b.append(layer.h_out.bias)
            wv = layer.v_conv.weight * layer.v_mask  # (2C, C, p+1, k)
            v_w.append(wv[:, :, :p] if layer.mask_a else wv)
            vh_w.append(layer.v_to_h.weight[:, :, 0, 0].t())  # (2C, 2C)
            vh_b.append(layer.v_to_h.bias)
        head1, head2 = self.head[0], self.head[2]
        hd1_w, hd1_b = head1.weight[:, :, 0, 0].t(), head1.bias
        hd2_w, hd2_b = head2.weight[:, :, 0, 0].t(), head2.bias
        emb = self.embedding.weight
        codes = torch.zeros(B, G, G, dtype=torch.long, device=dev)
        all_logits = torch.zeros(B, G, G, self.K, device=dev)
        v2h = [torch.empty(B, G, 2 * C, device=dev, dtype=dtype) for _ in range(L)]
        for i in range(G):
            # Vertical stacks for row i, layer by layer (layer l+1 reads layer l's rows i-p..i).
            for l, layer in enumerate(self.layers):
                p = ps[l]
                rows = vbuf[l][:, :, i : i + (p if layer.mask_a else p + 1)]  # padded rows i-p..i(-1)
                v_pre = F.conv2d(rows, v_w[l], layer.v_conv.bias)  # (B, 2C, 1, G)
                v_pre_cl = v_pre[:, :, 0].transpose(1, 2)  # (B, G, 2C)
                c = cond_cl[l][:, i] if spatial else cond_cl[l][:, 0]  # (B, G|1, 2C)
                # v->h term plus everything else constant along the row: h bias and conditioning.
                v2h[l] = torch.addmm(vh_b[l] + h_b[l], v_pre_cl.reshape(B * G, 2 * C), vh_w[l]).view(B, G, 2 * C)
                v2h[l] = v2h[l] + c
                if l + 1 < L:
                    v_out = gate((v_pre_cl + c).transpose(1, 2))  # (B, C, G)
                    q = ps[l + 1]
                    vbuf[l + 1][:, :, i + q, q : q + G] = v_out
            # Horizontal stacks position by position.
            for j in range(G):
                for l, layer in enumerate(self.layers):
                    p = ps[l]
                    n = p if layer.mask_a else p + 1
                    window = hbuf[l][:, i, j : j + n].reshape(B, n * C)  # cols j-p..j(-1)
                    h_pre = torch.addmm(v2h[l][:, j], window, h_w[l])  # v2h holds v->h + bias + cond
                    a, b = h_pre.chunk(2, dim=1)
                    h_out = torch.addmm(o_b[l], torch.tanh(a) * torch.sigmoid(b), o_w[l])
                    if layer.residual:
                        h_out = h_out + hbuf[l][:, i, j + p]
                    if l + 1 < L:
                        hbuf[l + 1][:, i, j + ps[l + 1]] = h_out
                hidden = torch.relu(torch.addmm(hd1_b, h_out, hd1_w))
                logits = torch.addmm(hd2_b, hidden, hd2_w)  # (B, K)
                all_logits[:, i, j] = logits
                code = self._draw(logits, temperature, generator)
                codes[:, i, j] = code
                e = emb[code]  # (B, C)
                vbuf[0][:, :, i + ps[0], j + ps[0]] = e
                hbuf[0][:, i, j + ps[0]] = e
        return codes, all_logits
