#!/usr/bin/env python3
"""Exports the published ARiADNE PolicyNet to ONNX for the ONNX Runtime comparison.

The network is written here from ../shared/docs/reference-setting.md ("Network"), with
the published parameter names, and loads the published weights of the reference
fixtures (policy_state_dict.pth). Before exporting, it must reproduce the fixtures'
log-probabilities on every case of network_cases.json (1e-4, the fixtures' README):
that is what makes the exported graph the published network and not a look-alike.
The export takes the inputs the published test worker feeds: node features, the dense
edge mask, the current node and its neighbour list, and the neighbour-list mask.

usage: export_published_policy.py FIXTURES_DIR OUT.onnx
"""
import json
import math
import sys

import torch
from torch import nn


class MultiHeadAttention(nn.Module):
    def __init__(self, d, heads):
        super().__init__()
        self.heads, self.dh = heads, d // heads
        self.w_query = nn.Parameter(torch.empty(heads, d, self.dh))
        self.w_key = nn.Parameter(torch.empty(heads, d, self.dh))
        self.w_value = nn.Parameter(torch.empty(heads, d, self.dh))
        self.w_out = nn.Parameter(torch.empty(heads, self.dh, d))

    def forward(self, q, kv, mask):  # q: b x nq x d, kv: b x nk x d, mask: b x nq x nk (1 masked)
        b, nq, d = q.shape
        nk = kv.shape[1]
        Q = torch.matmul(q.reshape(-1, d), self.w_query).view(self.heads, b, nq, self.dh)
        K = torch.matmul(kv.reshape(-1, d), self.w_key).view(self.heads, b, nk, self.dh)
        V = torch.matmul(kv.reshape(-1, d), self.w_value).view(self.heads, b, nk, self.dh)
        u = torch.matmul(Q, K.transpose(2, 3)) / math.sqrt(self.dh)
        u = u.masked_fill(mask.unsqueeze(0) > 0, -1e8)
        heads = torch.matmul(torch.softmax(u, dim=-1), V)  # heads x b x nq x dh
        out = heads.permute(1, 2, 0, 3).reshape(-1, self.heads * self.dh)
        return torch.mm(out, self.w_out.view(-1, d)).view(b, nq, d)


class Normalization(nn.Module):
    def __init__(self, d):
        super().__init__()
        self.normalizer = nn.LayerNorm(d)

    def forward(self, x):
        return self.normalizer(x)


class Layer(nn.Module):
    def __init__(self, d, heads, ff):
        super().__init__()
        self.multiHeadAttention = MultiHeadAttention(d, heads)
        self.normalization1 = Normalization(d)
        self.feedForward = nn.Sequential(nn.Linear(d, ff), nn.ReLU(), nn.Linear(ff, d))
        self.normalization2 = Normalization(d)

    def forward(self, x, memory, mask):
        # Encoder: memory is None, the layer attends over its own normalised input.
        q = self.normalization1(x)
        kv = q if memory is None else self.normalization1(memory)
        h = x + self.multiHeadAttention(q, kv, mask)
        return h + self.feedForward(self.normalization2(h))


class Stack(nn.Module):
    def __init__(self, d, heads, ff, layers):
        super().__init__()
        self.layers = nn.ModuleList(Layer(d, heads, ff) for _ in range(layers))


class PolicyNet(nn.Module):
    def __init__(self, input_dim=4, d=128, heads=8, ff=512, encoder_layers=6, clip=10.0):
        super().__init__()
        self.d, self.clip = d, clip
        self.initial_embedding = nn.Linear(input_dim, d)
        self.current_embedding = nn.Linear(2 * d, d)
        self.encoder = Stack(d, heads, ff, encoder_layers)
        self.decoder = Stack(d, heads, ff, 1)
        self.pointer = nn.Module()
        self.pointer.w_query = nn.Parameter(torch.empty(d, d))
        self.pointer.w_key = nn.Parameter(torch.empty(d, d))

    def forward(self, node_inputs, edge_mask, current_index, neighbor_list, neighbor_mask):
        # node_inputs: 1 x n x 4; edge_mask: 1 x n x n (1: not a neighbour);
        # current_index: 1 x 1 (int64); neighbor_list: 1 x k (int64); neighbor_mask: 1 x 1 x k.
        h = self.initial_embedding(node_inputs)
        for layer in self.encoder.layers:
            h = layer(h, None, edge_mask)
        current = torch.index_select(h, 1, current_index.view(-1))  # 1 x 1 x d
        no_padding = torch.zeros(1, 1, h.shape[1], dtype=edge_mask.dtype)
        t = self.decoder.layers[0](current, h, no_padding)
        query = self.current_embedding(torch.cat((t, current), dim=-1))
        neighbours = torch.index_select(h, 1, neighbor_list.view(-1))  # 1 x k x d
        q = torch.matmul(query, self.pointer.w_query)
        k = torch.matmul(neighbours, self.pointer.w_key)
        u = self.clip * torch.tanh(torch.matmul(q, k.transpose(1, 2)) / math.sqrt(self.d))
        u = u.masked_fill(neighbor_mask > 0, -1e8)
        return torch.log_softmax(u, dim=-1).view(1, -1)


def case_inputs(case, k=20):
    nodes = case["node_inputs"]
    n = len(nodes)
    edge_mask = torch.ones(1, n, n)
    for i, row in enumerate(case["node_neighbors"]):
        for j in row:
            edge_mask[0, i, j] = 0
    neighbour_list = list(case["neighbor_list"]) + [0] * (k - len(case["neighbor_list"]))
    neighbour_mask = torch.tensor([[[1.0 if (e == 0 or v == 0) else 0.0
                                     for e, v in enumerate(neighbour_list)]]])
    return (torch.tensor([nodes], dtype=torch.float32), edge_mask,
            torch.tensor([[case["current_index"]]], dtype=torch.int64),
            torch.tensor([neighbour_list], dtype=torch.int64), neighbour_mask)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    fixtures, out = sys.argv[1], sys.argv[2]
    net = PolicyNet()
    net.load_state_dict(torch.load(f"{fixtures}/policy_state_dict.pth", map_location="cpu"))
    net.eval()
    cases = json.load(open(f"{fixtures}/network_cases.json"))
    cases = cases["cases"] if isinstance(cases, dict) else cases
    worst = 0.0
    with torch.no_grad():
        for case in cases:
            if case.get("padded_to") is not None:
                continue  # The export takes no node padding; padded cases repeat unpadded ones.
            logp = net(*case_inputs(case))[0]
            for e, expected in enumerate(case["expected_policy_logp"]):
                if expected > -1e7:
                    worst = max(worst, abs(float(logp[e]) - expected))
    print(f"published cases: worst |log p - fixture| = {worst:.2e}")
    if not worst < 1e-4:
        sys.exit("the network does not reproduce the fixtures; not exporting")
    example = case_inputs(cases[0])
    torch.onnx.export(net, example, out, opset_version=13,
                      input_names=["node_inputs", "edge_mask", "current_index",
                                   "neighbor_list", "neighbor_mask"],
                      output_names=["logp"],
                      dynamic_axes={"node_inputs": {1: "n"}, "edge_mask": {1: "n", 2: "n"}})
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
