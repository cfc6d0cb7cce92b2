"""PyTorch half of nn_infer.sh: loads the networks and inputs that
crates/cinet-nn/examples/infer_one.rs wrote to DIR, checks that PyTorch's
answers are cinet's, then times batch-1 inference (torch.inference_mode, one
thread, as the online loop runs one network on one thread) in the same
output format."""
import argparse, json, statistics, struct, sys, time
from pathlib import Path
import numpy as np
import torch

SEQS, ROUNDS = 64, 30

def read_safetensors(path):
    b = Path(path).read_bytes()
    n = struct.unpack("<Q", b[:8])[0]
    header = json.loads(b[8:8 + n])
    meta = header.pop("__metadata__", {})
    tensors = {}
    for k, v in header.items():
        lo, hi = v["data_offsets"]
        arr = np.frombuffer(b[8 + n + lo:8 + n + hi], dtype="<f4").reshape(v["shape"])
        tensors[k] = torch.from_numpy(arr.copy())
    return meta, tensors

ap = argparse.ArgumentParser()
ap.add_argument("dir")
ap.add_argument("--threads", type=int, default=1)
a = ap.parse_args()
torch.set_num_threads(a.threads)
print(f"threads: {torch.get_num_threads()} (torch {torch.__version__})")
d = Path(a.dir)
worst = 0.0
for f in sorted(d.glob("*.safetensors")):
    name = f.name[: -len(".safetensors")]
    meta, sd = read_safetensors(f)
    cell = {"rnn": torch.nn.RNN, "gru": torch.nn.GRU, "lstm": torch.nn.LSTM}[meta["cell"]]
    inp, hid, layers = int(meta["input"]), int(meta["hidden"]), int(meta["layers"])
    rnn = cell(inp, hid, layers, batch_first=True)
    rnn.load_state_dict({k: v for k, v in sd.items() if not k.startswith("head.")})
    head = torch.nn.Linear(hid, 1)
    head.load_state_dict({"weight": sd["head.weight"], "bias": sd["head.bias"]})
    x = np.fromfile(d / f"{name}.inputs.f32", dtype="<f4").reshape(SEQS, -1, inp)
    seqs = [torch.from_numpy(x[i:i + 1].copy()) for i in range(SEQS)]
    want = [float(line) for line in (d / f"{name}.p.txt").read_text().split()]

    def predict(s):
        out, _ = rnn(s)
        return torch.sigmoid(head(out[:, -1]))

    with torch.inference_mode():
        got = [float(predict(s)) for s in seqs]
        gap = max(abs(g - w) for g, w in zip(got, want))
        worst = max(worst, gap)
        rounds = []
        for _ in range(ROUNDS):
            start = time.perf_counter()
            for s in seqs:
                predict(s)
            rounds.append((time.perf_counter() - start) * 1e6 / SEQS)
    print(f"{name}: {statistics.median(rounds):.2f} us a sequence (median of {ROUNDS} rounds); "
          f"largest |p - cinet's p| {gap:.2e}")
if worst > 1e-4:
    sys.exit(f"PyTorch's answers are not cinet's (largest gap {worst:.2e})")
