"""PyTorch half of nn_vs_pytorch.sh: the same workload and output format as
crates/cinet-nn/examples/throughput.rs."""
import argparse, statistics, time
import torch

ap = argparse.ArgumentParser()
ap.add_argument("--threads", type=int, default=2)
a = ap.parse_args()
torch.set_num_threads(a.threads)
torch.manual_seed(1)
N, L, I, H, B = 3000, 10, 1000, 50, 100
x = torch.rand(N, L, I)
y = (torch.rand(N) < 0.5).float()

class Net(torch.nn.Module):
    def __init__(self, cell, layers):
        super().__init__()
        rnn = {"lstm": torch.nn.LSTM, "gru": torch.nn.GRU, "rnn": torch.nn.RNN}[cell]
        self.rnn = rnn(I, H, num_layers=layers, batch_first=True)
        self.head = torch.nn.Linear(H, 1)
    def forward(self, x):
        out, _ = self.rnn(x)
        return self.head(out[:, -1]).squeeze(1)

print(f"threads: {torch.get_num_threads()} (torch {torch.__version__})")
for cell, layers in [("lstm", 3), ("gru", 1), ("rnn", 1)]:
    net = Net(cell, layers)
    opt = torch.optim.Adam(net.parameters(), lr=1e-3)
    rates = []
    for _ in range(5):
        start = time.perf_counter()
        perm = torch.randperm(N)
        for i in range(0, N, B):
            idx = perm[i:i + B]
            opt.zero_grad()
            loss = torch.nn.functional.binary_cross_entropy_with_logits(net(x[idx]), y[idx])
            loss = loss + 1e-3 * sum((p * p).sum() for n, p in net.named_parameters() if "weight" in n)
            loss.backward()
            opt.step()
        rates.append(N / (time.perf_counter() - start))
    print(f"{cell}-{layers}: {statistics.median(rates):.0f} training sequences/s (median; best {max(rates):.0f})")
