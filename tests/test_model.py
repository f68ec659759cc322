"""The networks, their losses, training and checkpoints, on tiny configs and real fonts."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest
import torch

from model.nets.deepvecfont import (DeepVecFont, NeuralRasterizer, SuperResolution, load_checkpoint,
                               make_config, mdn_nll, sample_mdn, save_checkpoint)
from model.outline.glyph import CHARS, END, MOVE, N_CHARS
from model.training.options import TrainOptions

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def train_args(data, run, **kw):
    a = dict(data=data, run=run, preset="tiny", config=None, minutes=0, steps=0, max_steps=40,
             resume=False, device="cpu", ndr=None, seed=0, log_every=1, val_every=1000,
             val_fonts=4, checkpoint_minutes=10.0, amp="auto")
    a.update(kw)
    return TrainOptions(**a)


def read_log(run):
    return [json.loads(line) for line in open(os.path.join(run, "log.jsonl"))]


@pytest.mark.slow
def test_every_loss_term_goes_down(dejavu_dataset, tmp_path):
    from model.training.loop import train

    ndr_run = str(tmp_path / "ndr")
    train("ndr", train_args(dejavu_dataset, ndr_run, max_steps=60, config={"lr": 3e-3}))
    ndr_log = [r for r in read_log(ndr_run) if "l1" in r]
    assert np.mean([r["l1"] for r in ndr_log[-5:]]) < 0.8 * ndr_log[0]["l1"]

    run = str(tmp_path / "main")
    train("main", train_args(dejavu_dataset, run, max_steps=60, ndr=os.path.join(ndr_run, "last.pt"),
                             config={"lr": 3e-3}))
    log = [r for r in read_log(run) if "total" in r]
    first = log[0]
    for term in ("l1", "ce", "mdn", "kl", "ras", "total"):
        late = np.mean([r[term] for r in log[-8:]])
        assert late < first[term], f"{term}: first {first[term]:.4f}, last steps {late:.4f}"

    sr_run = str(tmp_path / "sr")
    train("sr", train_args(dejavu_dataset, sr_run, max_steps=25, config={"lr": 3e-3}))
    sr_log = [r for r in read_log(sr_run) if "l1" in r]
    assert np.mean([r["l1"] for r in sr_log[-5:]]) < sr_log[0]["l1"]


def test_aggregate_kl_is_the_moment_matched_kl():
    """aggregate_kl: the KL from N(0, 1) of the Gaussian with the batch mixture's moments,
    per dimension, averaged; zero when the codes spread exactly like the prior."""
    from model.nets.deepvecfont import aggregate_kl

    mu = torch.tensor([[0.0, 1.0], [1.0, 1.0], [2.0, 1.0]])  # dim 0: mean 1, var 1; dim 1: mean 1, var 0
    logvar = torch.log(torch.tensor([[0.5, 0.25]] * 3))
    want = 0.5 * ((1.5 + 1 - 1 - math.log(1.5)) + (0.25 + 1 - 1 - math.log(0.25))) / 2
    assert aggregate_kl(mu, logvar).item() == pytest.approx(want, rel=1e-6)

    x = torch.randn(64, 8, generator=torch.Generator().manual_seed(0), dtype=torch.float64)
    x = (x - x.mean(0)) / x.std(0) * math.sqrt(0.75)  # var μ 0.75 + σ² 0.25 = 1, mean 0
    assert abs(aggregate_kl(x, torch.full_like(x, math.log(0.25))).item()) < 1e-12
    assert aggregate_kl(0.5 * x, torch.full_like(x, math.log(0.25))).item() > 0.05  # codes too tight


@pytest.mark.slow
def test_aggregate_term_enters_the_training_loss(dejavu_dataset):
    """With w_agg > 0 the main model's loss gains aggregate_kl of the batch's posteriors,
    weighted; without it the term is absent."""
    from model.data.batches import Batcher
    from model.data.dataset import load_split
    from model.nets.deepvecfont import aggregate_kl

    cfg = make_config("tiny", w_agg=0.5, w_ras=0.0)
    torch.manual_seed(0)
    net = DeepVecFont(cfg)
    batch = {k: torch.as_tensor(v) for k, v in Batcher(load_split(dejavu_dataset, "train"), cfg).batch().items()}
    torch.manual_seed(1)
    with_agg = net(batch)
    net.cfg = make_config("tiny", w_agg=0.0, w_ras=0.0)
    torch.manual_seed(1)
    without = net(batch)
    assert "agg" not in without
    with torch.no_grad():
        mu, logvar = net.encode(batch["ref_images"], batch["ref_types"], batch["ref_args"],
                                batch["ref_chars"], batch["ref_lengths"], batch["ref_mask"])
    assert with_agg["agg"].item() == pytest.approx(aggregate_kl(mu, logvar).item(), rel=1e-5)
    assert with_agg["agg"].item() > 0
    assert (with_agg["total"] - without["total"]).item() == pytest.approx(0.5 * with_agg["agg"].item(), rel=1e-4)


@pytest.mark.slow
def test_bf16_autocast_trains(dejavu_dataset, tmp_path):
    """The GPU's mixed precision (bf16 autocast, the default under --device cuda) run on the
    CPU: the same first step as fp32 within bf16's rounding, though not bit-equal, and every
    loss term still goes down."""
    from model.training.loop import train

    cfg = {"lr": 3e-3, "w_ras": 0.0}
    fp32, bf16 = str(tmp_path / "fp32"), str(tmp_path / "bf16")
    train("main", train_args(dejavu_dataset, fp32, max_steps=1, config=cfg))
    train("main", train_args(dejavu_dataset, bf16, max_steps=50, config=cfg, amp="bf16"))
    a, log = read_log(fp32)[0], [r for r in read_log(bf16) if "total" in r]
    assert a["amp"] == "fp32" and log[0]["amp"] == "bf16"
    # bf16 ran: the first step differs from fp32's somewhere (a term computed in fp32 under
    # autocast, e.g. the command cross-entropy, can agree to the log's 5 decimals on some CPUs)
    assert any(log[0][t] != a[t] for t in ("l1", "ce", "mdn", "kl")), "bf16 gave exactly the fp32 values"
    for term in ("l1", "ce", "mdn", "kl"):
        assert abs(log[0][term] - a[term]) < 0.05 * abs(a[term]) + 0.02, term
        late = np.mean([r[term] for r in log[-8:]])
        assert late < log[0][term], f"{term}: first {log[0][term]:.4f}, last steps {late:.4f}"


@pytest.mark.slow
def test_resume_continues_where_it_stopped(dejavu_dataset, tmp_path):
    """Ten steps in one go equal five steps, a stop, and five more after --resume."""
    from model.training.loop import train

    full, split = str(tmp_path / "full"), str(tmp_path / "split")
    cfg = {"w_ras": 0.0}
    a = train("main", train_args(dejavu_dataset, full, max_steps=10, config=cfg))
    train("main", train_args(dejavu_dataset, split, max_steps=5, config=cfg))
    b = train("main", train_args(dejavu_dataset, split, max_steps=10, config=cfg, resume=True))
    assert b["step"] == 10
    for (k, pa), (_, pb) in zip(a["module"].state_dict().items(), b["module"].state_dict().items()):
        assert torch.allclose(pa, pb, atol=1e-5), k


@pytest.mark.slow
def test_training_gives_back_the_sigterm_handler_it_found(dejavu_dataset, tmp_path):
    """While it trains a run stops on SIGTERM; once it ends, normally or by an error, the
    handler in force before it is back (a TERM to pytest, or to any caller, is not swallowed)."""
    import signal

    from model.training.loop import train

    def before(signum, frame):
        pass

    outer = signal.signal(signal.SIGTERM, before)
    try:
        train("main", train_args(dejavu_dataset, str(tmp_path / "ok"), max_steps=2, config={"w_ras": 0.0}))
        assert signal.getsignal(signal.SIGTERM) is before
        broken = tmp_path / "broken"  # its log is a folder: the first step's log line fails
        (broken / "log.jsonl").mkdir(parents=True)
        with pytest.raises(IsADirectoryError):
            train("main", train_args(dejavu_dataset, str(broken), max_steps=2, config={"w_ras": 0.0}))
        assert signal.getsignal(signal.SIGTERM) is before
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL if outer is None else outer)


@pytest.mark.slow
def test_checkpoint_round_trip_in_a_fresh_process(tmp_path):
    cfg = make_config("tiny")
    torch.manual_seed(0)
    mods = {"main": DeepVecFont(cfg).eval(), "sr": SuperResolution(cfg).eval()}
    path = str(tmp_path / "ck.pt")
    save_checkpoint(path, mods, cfg)
    torch.manual_seed(1)
    z = torch.randn(3, cfg.latent)
    chars = torch.tensor([0, 27, 51])
    with torch.no_grad():
        want_img = mods["main"].decode_image(z, chars)
        want_sr = mods["sr"](want_img)
    torch.save({"z": z, "chars": chars}, tmp_path / "inp.pt")
    script = (
        "import torch,sys; from model.nets.deepvecfont import load_checkpoint\n"
        f"torch.set_num_threads({torch.get_num_threads()})  # the same kernels' partitioning as here\n"
        f"cfg, m, _ = load_checkpoint({path!r})\n"
        f"inp = torch.load({str(tmp_path / 'inp.pt')!r}, weights_only=True)\n"
        "with torch.no_grad():\n"
        "    img = m['main'].decode_image(inp['z'], inp['chars']); sr = m['sr'](img)\n"
        f"torch.save({{'img': img, 'sr': sr, 'latent': cfg.latent}}, {str(tmp_path / 'out.pt')!r})\n")
    r = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    got = torch.load(tmp_path / "out.pt", weights_only=True)
    assert got["latent"] == cfg.latent
    assert torch.equal(got["img"], want_img) and torch.equal(got["sr"], want_sr)


def test_checkpoint_refuses_pickled_code(tmp_path):
    import pickle

    class Boom:
        def __reduce__(self):
            return (os.system, ("echo pwned > " + str(tmp_path / "pwned"),))

    path = tmp_path / "evil.pt"
    torch.save({"config": {}, "state": {}, "x": Boom()}, path)
    with pytest.raises(pickle.UnpicklingError):
        load_checkpoint(str(path))
    assert not (tmp_path / "pwned").exists()


def test_mdn_loss_matches_hand_computation():
    # two components: weights softmax([0, ln 3]) = (1/4, 3/4), means (0, 1), sigmas (1, 0.5)
    pi = torch.tensor([[0.0, math.log(3.0)]])
    mu = torch.tensor([[0.0, 1.0]])
    log_sigma = torch.log(torch.tensor([[1.0, 0.5]]))
    x = torch.tensor([0.5])

    def normal(v, m, s):
        return math.exp(-0.5 * ((v - m) / s) ** 2) / (s * math.sqrt(2 * math.pi))

    want = -math.log(0.25 * normal(0.5, 0.0, 1.0) + 0.75 * normal(0.5, 1.0, 0.5))
    assert abs(mdn_nll(pi, mu, log_sigma, x).item() - want) < 1e-6


def test_sampling_near_zero_temperature_takes_the_most_likely_mode():
    pi = torch.tensor([[[0.0, 2.0, -1.0]] * 6])  # (1, 6, 3): component 1 heaviest
    mu = torch.tensor([[[-3.0, 0.7, 5.0]] * 6])
    ls = torch.zeros(1, 6, 3)
    out = sample_mdn(pi, mu, ls, 1e-6)
    assert torch.allclose(out, torch.full((1, 6), 0.7))
    gen = torch.Generator().manual_seed(0)
    spread = torch.stack([sample_mdn(pi, mu, ls, 1.0, gen) for _ in range(200)])
    assert spread.std() > 0.5  # at temperature 1 it really samples


def test_any_number_of_references_any_characters():
    cfg = make_config("tiny")
    torch.manual_seed(0)
    model = DeepVecFont(cfg).eval()
    T, S = cfg.rows, cfg.image_size
    rng = np.random.default_rng(0)
    latents = []
    for R in range(1, 9):
        chars = torch.from_numpy(rng.choice(N_CHARS, (2, R))).long()
        images = torch.rand(2, R, S, S)
        types = torch.full((2, R, T), END)
        types[:, :, 0] = MOVE
        types[:, :, 1:4] = 1
        args = torch.randn(2, R, T, 6) * 0.05
        lengths = torch.full((2, R), 4)
        mask = torch.ones(2, R, dtype=torch.bool)
        with torch.no_grad():
            mu, logvar = model.encode(images, types, args, chars, lengths, mask)
            assert mu.shape == (2, cfg.latent) and logvar.shape == (2, cfg.latent)
            img = model.decode_image(mu, torch.tensor([5, 40]))
            assert img.shape == (2, S, S)
            ty, ar = model.sample_sequences(mu, torch.tensor([5, 40]), n=3, temperature=0.5)
            assert ty.shape == (2, 3, T) and ar.shape == (2, 3, T, 6)
            assert (ty[:, :, 0] == MOVE).all() and (ty[:, :, -1] == END).all()
        latents.append(mu)
        # padding references (mask False) must not change the code
        pad_mask = torch.cat([mask, torch.zeros(2, 1, dtype=torch.bool)], 1)
        with torch.no_grad():
            mu_pad, _ = model.encode(torch.cat([images, torch.rand(2, 1, S, S)], 1),
                                     torch.cat([types, types[:, :1]], 1), torch.cat([args, args[:, :1]], 1),
                                     torch.cat([chars, chars[:, :1]], 1), torch.cat([lengths, lengths[:, :1]], 1),
                                     pad_mask)
        assert torch.allclose(mu, mu_pad, atol=1e-5)
    assert not torch.allclose(latents[0], latents[-1])


def test_ndr_reads_soft_types():
    from model.nets.deepvecfont import gumbel_sequence

    cfg = make_config("tiny")
    ndr = NeuralRasterizer(cfg)
    logits = torch.randn(2, cfg.rows, 4, requires_grad=True)
    pi = torch.randn(2, cfg.rows, 6, cfg.n_gauss, requires_grad=True)
    mu = torch.randn(2, cfg.rows, 6, cfg.n_gauss, requires_grad=True)
    ls = torch.zeros(2, cfg.rows, 6, cfg.n_gauss, requires_grad=True)
    img = ndr(gumbel_sequence(logits, pi, mu, ls))
    img.mean().backward()
    for t in (logits, pi, mu, ls):
        assert t.grad is not None and t.grad.abs().sum() > 0


@pytest.mark.slow
def test_ddp_two_cpu_ranks_end_with_identical_weights(dejavu_dataset, tmp_path):
    run = tmp_path / "ddp"
    cmd = [sys.executable, "-m", "torch.distributed.run", "--nproc_per_node", "2", "--master_port", "29517",
           "-m", "model.train", "main", "--data", dejavu_dataset, "--run-dir", str(run), "--preset", "tiny",
           "--max-steps", "4", "--config", '{"w_ras": 0.0}', "--val-fonts", "4"]
    r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    ddp = [x["ddp"] for x in read_log(str(run)) if "ddp" in x]
    assert ddp and ddp[-1]["ranks"] == 2
    assert ddp[-1]["max_weight_diff"] == 0.0
    assert ddp[-1]["rows_per_rank"][0] > 0 and ddp[-1]["rows_disjoint"]


@pytest.mark.slow
def test_warm_start_reproduces_the_letters_before_training(dejavu_dataset, tmp_path):
    """A letters-only checkpoint widened to the 75-character set: the letters' images,
    sequences and codes are the old ones (to float rounding: the wider products sum in
    another order); the new slots draw something (the mean of
    the letters' conditioning), and a warm-started run trains them."""
    from model.data.dataset import load_split
    from model.nets.deepvecfont import Config, warm_start
    from model.outline.charset import FULL, LETTERS
    from model.training.loop import train

    cfg = make_config("tiny", w_ras=0.0)
    cfg.chars = LETTERS
    torch.manual_seed(3)
    old = DeepVecFont(cfg).eval()
    path = str(tmp_path / "letters.pt")
    save_checkpoint(path, {"main": old}, cfg)
    wide = warm_start(path, Config(**{**cfg.to_dict(), "chars": FULL})).eval()
    z = torch.randn(4, cfg.latent, generator=torch.Generator().manual_seed(0))
    letters = torch.tensor([0, 17, 26, 51])
    with torch.no_grad():
        assert torch.allclose(old.decode_image(z, letters), wide.decode_image(z, letters), atol=1e-6)
        torch.manual_seed(5)
        a = old.sample_sequences(z, letters, n=2, temperature=0.5)
        torch.manual_seed(5)
        b = wide.sample_sequences(z, letters, n=2, temperature=0.5)
        assert torch.equal(a[0], b[0]) and torch.allclose(a[1], b[1], atol=1e-5)
        digit = wide.decode_image(z, torch.tensor([52, 55, 60, 74]))
        assert digit.shape == (4, 64, 64) and digit.sum() > 0
    # the letters' encoder sees the same stack
    from model.data.batches import Batcher
    batch = Batcher(load_split(dejavu_dataset, "train"), cfg).batch(refs=[0, 1, 26, 27])
    with torch.no_grad():
        mu_old, _ = old.encode(batch["ref_images"], batch["ref_types"], batch["ref_args"], batch["ref_chars"],
                               batch["ref_lengths"], batch["ref_mask"])
        mu_new, _ = wide.encode(batch["ref_images"], batch["ref_types"], batch["ref_args"], batch["ref_chars"],
                                batch["ref_lengths"], batch["ref_mask"])
    assert torch.allclose(mu_old, mu_new, atol=1e-6)
    # a warm-started run on the 75-character dataset: the config is the checkpoint's, widened
    run = str(tmp_path / "warm")
    out = train("main", train_args(dejavu_dataset, run, max_steps=3, init=path, config={"w_ras": 0.0}))
    assert out["module"].cfg.chars == FULL and out["module"].cfg.latent == cfg.latent
    assert "l1" in out["val"]
    # validation is reported per group where the split has fonts with those glyphs
    from model.training.validation import make_val_batches, validate
    wide_cfg = out["module"].cfg
    train_split = load_split(dejavu_dataset, "train", FULL)
    assert any(np.asarray(train_split.get("present", r))[52:].all() for r in range(len(train_split)))
    batches = make_val_batches(train_split, wide_cfg, 4)
    assert set(batches) == {"letters", "digits", "punctuation"}
    v = validate("main", out["module"], None, batches, wide_cfg, torch.device("cpu"))
    assert {"l1", "mdn", "digits_l1", "digits_mdn", "punctuation_l1", "punctuation_ce"} <= set(v)


def test_targets_and_random_references_are_only_glyphs_a_font_has(tmp_path, dejavu_sans):
    """A font without digits and marks stays in the corpus; the batches never ask for its
    missing glyphs."""
    from conftest import build_cff_font
    from model.data.batches import Batcher
    from model.data.corpus import build
    from model.data.dataset import load_split
    from model.outline.charset import FULL, LETTERS

    fonts = tmp_path / "fonts"
    fonts.mkdir()
    build_cff_font(str(fonts / "Letters.otf"), dejavu_sans, chars=LETTERS, family="Letters Only")
    build([str(fonts)], str(tmp_path / "ds"), workers=1, progress=False)
    split = load_split(str(tmp_path / "ds"), "train", FULL) if load_split(str(tmp_path / "ds"), "train", FULL).fonts \
        else load_split(str(tmp_path / "ds"), "test", FULL)
    cfg = make_config("tiny", random_ref_prob=1.0, targets=40)
    cfg.chars = FULL
    batcher = Batcher(split, cfg, seed=0)
    for _ in range(20):
        b = batcher.batch(n_fonts=2)
        assert int(b["tgt_chars"].max()) < 52 and int(b["ref_chars"][b["ref_mask"]].max()) < 52
        assert (b["tgt_lengths"] > 0).all()
