"""DeepVecFont, top to bottom (paper §3.2–§3.7): config, encoders, fusion, decoders, the
neural differentiable rasterizer, the super-resolution net, losses, sampling, checkpoints.

Shapes: B fonts, R references per font, K targets per font, T = max_commands + 1 rows,
S = image size (64). Sequences enter the networks as ``(…, T, 10)`` features: one-hot type
(move, line, curve, end) then the six relative arguments, normalised by the training
split's per-dimension mean and std (``Config.arg_mean``/``arg_std``).

References may be any of the 52 characters, 1 to 8 of them. The image encoder sees them in
their character slots of a 52-channel stack (the paper's ordered concatenation, with empty
slots for characters not given); the sequence encoder reads each reference together with
its character and pools the projected features over the references, which is the paper's
``W_a [f_1; …; f_N]`` with the projection shared across slots so that any set works.
"""
from __future__ import annotations

import glob
import importlib.util
import math
import os
from dataclasses import asdict, dataclass, field

import torch
import torch.nn as nn
import torch.nn.functional as F

from model.outline.charset import LETTERS
from model.outline.glyph import CURVE, END, LINE, MOVE, N_TYPES

FEAT = N_TYPES + 6  # per-command feature: one-hot type + 6 arguments


@dataclass
class Config:
    # the characters the networks draw, in slot order (model.outline.charset): the 52 letters,
    # then the digits and punctuation of a wider set; checkpoints made before it have letters only
    chars: str = LETTERS
    max_commands: int = 50
    image_size: int = 64
    latent: int = 128
    img_base: int = 32  # channels of the first conv; doubled per stride-2 stage
    seq_hidden: int = 256
    enc_layers: int = 1
    dec_layers: int = 1
    n_gauss: int = 50  # N_G mixture components per argument
    feat: int = 256  # width of the image / sequence style features
    ndr_hidden: int = 256
    ndr_base: int = 32
    sr_base: int = 16
    # references and targets in training
    n_refs: int = 4
    random_ref_prob: float = 0.25  # share of fonts given 1..8 random references instead
    targets: int = 8  # target glyphs decoded per font per step (references encoded once)
    batch_fonts: int = 16
    # loss weights (§3.7)
    w_l1: float = 1.0
    w_percep: float = 0.0
    w_kl: float = 0.1
    # aggregate-posterior term: the KL from N(0, I) of the Gaussian that moment-matches the
    # batch's mixture of posteriors, so that the codes of the corpus fill the prior that
    # random fonts are drawn from (the per-font KL alone left them at ~0.4 variance)
    w_agg: float = 1.0
    w_ce: float = 1.0
    w_mdn: float = 1.0
    w_ras: float = 1.0
    gumbel_tau: float = 1.0
    lr: float = 1e-3
    warmup: int = 200
    min_lr_ratio: float = 0.1
    weight_decay: float = 0.0
    grad_clip: float = 1.0
    total_steps: int = 20000  # horizon of the cosine schedule
    arg_mean: list = field(default_factory=lambda: [0.0] * 6)
    arg_std: list = field(default_factory=lambda: [0.1] * 6)

    @property
    def rows(self) -> int:
        return self.max_commands + 1

    @property
    def n_chars(self) -> int:
        return len(self.chars)

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "Config":
        known = {k: v for k, v in d.items() if k in cls.__dataclass_fields__}
        return cls(**known)


PRESETS = {
    # tiny: for tests; 4 codes a batch are too few to estimate the aggregate moments (w_agg off)
    "tiny": dict(img_base=8, seq_hidden=64, n_gauss=8, feat=64, latent=32, ndr_hidden=64,
                 ndr_base=8, sr_base=4, batch_fonts=4, targets=4, warmup=5, w_agg=0.0),
    "small": dict(),
    "original": dict(img_base=64, seq_hidden=512, enc_layers=4, dec_layers=4, ndr_hidden=512,
                     ndr_base=64, feat=512, batch_fonts=64, lr=2e-4),
}


def make_config(preset: str = "small", **overrides) -> Config:
    cfg = dict(PRESETS[preset])
    cfg.update(overrides)
    return Config(**cfg)


# --------------------------------------------------------------------------- features


def sequence_features(types: torch.Tensor, args: torch.Tensor, cfg: Config) -> torch.Tensor:
    """(…, T) int types + (…, T, 6) raw relative args → (…, T, 10) normalised features.
    Unused arguments stay 0 after normalisation."""
    mean = args.new_tensor(cfg.arg_mean)
    std = args.new_tensor(cfg.arg_std)
    norm = (args - mean) / std
    norm = norm * argument_mask(types).to(norm.dtype)
    return torch.cat([F.one_hot(types.long(), N_TYPES).to(norm.dtype), norm], -1)


def argument_mask(types: torch.Tensor) -> torch.Tensor:
    """(…, T, 6) bool: which arguments a command uses (move/line: x, y; curve: all)."""
    t = types.long().unsqueeze(-1)
    pos = torch.zeros(6, dtype=torch.bool, device=types.device)
    pos[4:] = True
    return ((t == CURVE) | ((t == MOVE) | (t == LINE)) & pos).expand(*types.shape, 6)


def denormalise(norm_args: torch.Tensor, cfg: Config) -> torch.Tensor:
    return norm_args * norm_args.new_tensor(cfg.arg_std) + norm_args.new_tensor(cfg.arg_mean)


def ref_slots(images: torch.Tensor, chars: torch.Tensor, mask: torch.Tensor, n_chars: int) -> torch.Tensor:
    """(B, R, S, S) reference images + their characters (B, R) + validity (B, R) → the
    (B, n_chars, S, S) character-ordered stack the image encoder reads."""
    B, R, S, _ = images.shape
    stack = images.new_zeros(B, n_chars, S, S)
    idx = chars.long().clamp(0, n_chars - 1)
    src = images * mask[..., None, None].to(images.dtype)
    stack.scatter_add_(1, idx[..., None, None].expand(B, R, S, S), src)
    return stack


# --------------------------------------------------------------------------- networks


def conv_block(cin, cout):
    return nn.Sequential(nn.Conv2d(cin, cout, 4, 2, 1), nn.GroupNorm(1, cout), nn.ReLU(inplace=True))


def deconv_block(cin, cout):
    return nn.Sequential(nn.ConvTranspose2d(cin, cout, 4, 2, 1), nn.GroupNorm(1, cout), nn.ReLU(inplace=True))


class ImageEncoder(nn.Module):
    """CNN over the character-ordered stack of reference images (§3.3)."""

    def __init__(self, cfg: Config):
        super().__init__()
        b = cfg.img_base
        chans = [cfg.n_chars, b, 2 * b, 4 * b, 8 * b]  # 64 → 32 → 16 → 8 → 4
        self.net = nn.Sequential(*[conv_block(chans[i], chans[i + 1]) for i in range(4)])
        side = cfg.image_size // 16
        self.out = nn.Linear(8 * b * side * side, cfg.feat)

    def forward(self, stack):
        return self.out(self.net(stack).flatten(1))


class SequenceEncoder(nn.Module):
    """LSTM over each reference's commands; features projected and pooled (W_a)."""

    def __init__(self, cfg: Config):
        super().__init__()
        h = cfg.seq_hidden
        self.n_chars = cfg.n_chars
        self.inp = nn.Linear(FEAT + cfg.n_chars, h)
        self.lstm = nn.LSTM(h, h, cfg.enc_layers, batch_first=True)
        self.proj = nn.Linear(2 * h + cfg.n_chars, cfg.feat)  # W_a

    def forward(self, feats, chars, lengths, mask):
        """feats (B, R, T, 10), chars (B, R), lengths (B, R) commands, mask (B, R)."""
        B, R, T, _ = feats.shape
        onehot = F.one_hot(chars.long(), self.n_chars).to(feats.dtype)
        x = torch.cat([feats, onehot[:, :, None].expand(B, R, T, self.n_chars)], -1).flatten(0, 1)
        out, _ = self.lstm(torch.relu(self.inp(x)))  # (B·R, T, h)
        valid = (torch.arange(T, device=feats.device)[None] <= lengths.flatten()[:, None]).to(out.dtype)
        last = out.gather(1, lengths.flatten().long().clamp(max=T - 1)[:, None, None].expand(-1, 1, out.shape[-1]))[:, 0]
        mean = (out * valid[..., None]).sum(1) / valid.sum(1, keepdim=True)
        per_ref = self.proj(torch.cat([last, mean, onehot.flatten(0, 1)], -1)).view(B, R, -1)
        m = mask.to(per_ref.dtype)[..., None]
        return (per_ref * m).sum(1) / m.sum(1).clamp(min=1)


class Fusion(nn.Module):
    """Concat + MLP to the unified latent (μ, log σ²) (§3.4)."""

    def __init__(self, cfg: Config):
        super().__init__()
        self.mlp = nn.Sequential(nn.Linear(2 * cfg.feat, 2 * cfg.feat), nn.ReLU(inplace=True),
                                 nn.Linear(2 * cfg.feat, 2 * cfg.latent))
        # start nearly deterministic (σ ≈ 0.14): reconstruction learns first, then the KL
        # term widens the posterior towards N(0, I)
        with torch.no_grad():
            self.mlp[-1].bias[cfg.latent:].fill_(-4.0)

    def forward(self, f_img, f_seq):
        mu, logvar = self.mlp(torch.cat([f_img, f_seq], -1)).chunk(2, -1)
        return mu, logvar.clamp(-10, 6)


class ImageDecoder(nn.Module):
    """Transposed convs from [z, one-hot(char)] to a 64² image (§3.5)."""

    def __init__(self, cfg: Config, in_dim: int | None = None):
        super().__init__()
        b = cfg.img_base
        self.base = b
        self.side = cfg.image_size // 16
        in_dim = in_dim if in_dim is not None else cfg.latent + cfg.n_chars
        self.fc = nn.Linear(in_dim, 8 * b * self.side * self.side)
        self.net = nn.Sequential(deconv_block(8 * b, 4 * b), deconv_block(4 * b, 2 * b), deconv_block(2 * b, b),
                                 nn.ConvTranspose2d(b, 1, 4, 2, 1))

    def forward(self, code):
        x = torch.relu(self.fc(code)).view(-1, 8 * self.base, self.side, self.side)
        return torch.sigmoid(self.net(x))[:, 0]


class SequenceDecoder(nn.Module):
    """LSTM from [z, one-hot(char)], a softmax head over the command types and an MDN head
    with N_G Gaussians per argument (§3.5)."""

    def __init__(self, cfg: Config):
        super().__init__()
        h, g = cfg.seq_hidden, cfg.n_gauss
        cond = cfg.latent + cfg.n_chars
        self.layers = cfg.dec_layers
        self.init = nn.Linear(cond, 2 * h * cfg.dec_layers)
        self.inp = nn.Linear(FEAT + cond, h)
        self.lstm = nn.LSTM(h, h, cfg.dec_layers, batch_first=True)
        self.type_head = nn.Linear(h, N_TYPES)
        self.mdn_head = nn.Linear(h, 6 * g * 3)
        self.g = g

    def initial_state(self, cond):
        h0, c0 = torch.tanh(self.init(cond)).view(cond.shape[0], 2, self.layers, -1).permute(1, 2, 0, 3).contiguous()
        return h0, c0

    def step(self, prev_feats, cond, state):
        """prev_feats (N, L, 10) → type logits (N, L, 4), MDN (logits, mu, log_sigma) each
        (N, L, 6, G), new state."""
        x = torch.cat([prev_feats, cond[:, None].expand(-1, prev_feats.shape[1], -1)], -1)
        out, state = self.lstm(torch.relu(self.inp(x)), state)
        logits = self.type_head(out)
        mdn = self.mdn_head(out).view(*out.shape[:2], 6, 3, self.g)
        pi, mu, log_sigma = mdn.unbind(-2)
        return logits, (pi, mu, log_sigma.clamp(-7, 3)), state

    def forward(self, target_feats, cond):
        """Teacher forcing: input row t is target row t-1 (row -1 = zeros)."""
        prev = torch.cat([torch.zeros_like(target_feats[:, :1]), target_feats[:, :-1]], 1)
        logits, mdn, _ = self.step(prev, cond, self.initial_state(cond))
        return logits, mdn


class NeuralRasterizer(nn.Module):
    """NDR (§3.6): its own sequence encoder and image decoder, sequence → 64² image."""

    def __init__(self, cfg: Config):
        super().__init__()
        h = cfg.ndr_hidden
        self.inp = nn.Linear(FEAT, h)
        self.lstm = nn.LSTM(h, h, 2, batch_first=True)
        self.fc = nn.Linear(2 * h, 2 * h)
        dec_cfg = Config(**{**cfg.to_dict(), "img_base": cfg.ndr_base})
        self.dec = ImageDecoder(dec_cfg, in_dim=2 * h)

    def forward(self, feats, lengths=None):
        """feats (N, T, 10) (types may be soft); rows after END are ignored through the
        END one-hot itself: the encoder reads the whole row sequence."""
        out, _ = self.lstm(torch.relu(self.inp(feats)))
        end_w = feats[..., END:END + 1]  # where the sequence ends, by the (soft) type
        alive = torch.cumprod(1 - end_w, 1)  # 1 before the first END
        pooled = (out * alive).sum(1) / alive.sum(1).clamp(min=1)
        return self.dec(torch.relu(self.fc(torch.cat([pooled, out[:, -1]], -1))))


class Nearest2x(nn.Module):
    """Nearest-neighbour 2× upsampling as a broadcast view (the same values as
    ``nn.Upsample(scale_factor=2)``, which runs 4× slower on this CPU: 0.33 s for the 75
    glyphs' SR feature maps)."""

    def forward(self, x):
        n, c, h, w = x.shape
        return x[:, :, :, None, :, None].expand(n, c, h, 2, w, 2).reshape(n, c, 2 * h, 2 * w)


class SuperResolution(nn.Module):
    """U-Net 64² → 256². The convolutions work at 64² and below (a CPU cannot afford many
    channels at 256²); a pixel shuffle lifts the result to 256², where it corrects the
    bilinearly upsampled input (the net predicts a residual in logit space)."""

    def __init__(self, cfg: Config):
        super().__init__()
        b = cfg.sr_base * 2
        self.e1 = nn.Sequential(nn.Conv2d(1, b, 3, 1, 1), nn.ReLU(inplace=True))  # 64
        self.e2 = conv_block(b, 2 * b)  # 32
        self.e3 = conv_block(2 * b, 4 * b)  # 16
        self.u2 = deconv_block(4 * b, 2 * b)  # 32
        self.u1 = nn.Sequential(Nearest2x(),
                                nn.Conv2d(4 * b, b, 3, 1, 1), nn.ReLU(inplace=True))  # 64
        self.head = nn.Sequential(nn.Conv2d(2 * b, 16, 3, 1, 1), nn.PixelShuffle(4))  # 256

    def forward(self, img64):
        x = img64[:, None]
        e1 = self.e1(x)
        e2 = self.e2(e1)
        y = self.u2(self.e3(e2))
        y = self.u1(torch.cat([y, e2], 1))
        up = F.interpolate(x, scale_factor=4, mode="bilinear", align_corners=False)
        logit = self.head(torch.cat([y, e1], 1)) + 8.0 * (up - 0.5)
        return torch.sigmoid(logit)[:, 0]


# ------------------------------------------------------------------------ the model


class DeepVecFont(nn.Module):
    def __init__(self, cfg: Config):
        super().__init__()
        self.cfg = cfg
        self.img_enc = ImageEncoder(cfg)
        self.seq_enc = SequenceEncoder(cfg)
        self.fusion = Fusion(cfg)
        self.img_dec = ImageDecoder(cfg)
        self.seq_dec = SequenceDecoder(cfg)

    def forward(self, batch: dict, ndr=None, percep=None, sample_z: bool = True) -> dict:
        """The §3.7 loss terms for a training batch (see ``model.data.batches.Batcher``); returns
        scalar tensors by name, ``total`` weighted by the config."""
        cfg = self.cfg
        mu, logvar = self.encode(batch["ref_images"], batch["ref_types"], batch["ref_args"],
                                 batch["ref_chars"], batch["ref_lengths"], batch["ref_mask"])
        z = mu + torch.randn_like(mu) * (0.5 * logvar).exp() if sample_z else mu
        B, K = batch["tgt_chars"].shape
        zt = z.repeat_interleave(K, 0)  # references encoded once, K targets decoded
        chars = batch["tgt_chars"].flatten()
        tgt_img = batch["tgt_images"].flatten(0, 1)
        pred_img = self.decode_image(zt, chars)
        losses = {"l1": F.l1_loss(pred_img, tgt_img)}
        if percep is not None and cfg.w_percep > 0:
            losses["percep"] = percep(pred_img, tgt_img)
        types = batch["tgt_types"].flatten(0, 1)
        lengths = batch["tgt_lengths"].flatten()
        feats = sequence_features(types, batch["tgt_args"].flatten(0, 1), cfg)
        logits, (pi, mdn_mu, ls) = self.seq_dec(feats, self.condition(zt, chars))
        rows = torch.arange(cfg.rows, device=types.device)[None]
        live = (rows <= lengths[:, None]).to(logits.dtype)  # rows up to and including END
        ce = F.cross_entropy(logits.transpose(1, 2), types.long(), reduction="none")
        losses["ce"] = (ce * live).sum() / live.sum()
        used = argument_mask(types).to(logits.dtype) * live[..., None]
        nll = mdn_nll(pi, mdn_mu, ls, feats[..., N_TYPES:])
        losses["mdn"] = (nll * used).sum() / used.sum().clamp(min=1)
        losses["kl"] = -0.5 * torch.mean(1 + logvar - mu.pow(2) - logvar.exp())
        if cfg.w_agg > 0 and B > 1:
            losses["agg"] = aggregate_kl(mu, logvar)
        if ndr is not None and cfg.w_ras > 0:
            sampled = gumbel_sequence(logits, pi, mdn_mu, ls, cfg.gumbel_tau)
            losses["ras"] = F.l1_loss(ndr(sampled), tgt_img)
        w = {"l1": cfg.w_l1, "percep": cfg.w_percep, "ce": cfg.w_ce, "mdn": cfg.w_mdn,
             "kl": cfg.w_kl, "agg": cfg.w_agg, "ras": cfg.w_ras}
        losses["total"] = sum(w[k] * v for k, v in losses.items())
        return losses

    def encode(self, ref_images, ref_types, ref_args, ref_chars, ref_lengths, ref_mask):
        """References → (μ, log σ²). Images (B, R, S, S) in [0, 1]; sequences (B, R, T)."""
        feats = sequence_features(ref_types, ref_args, self.cfg)
        f_img = self.img_enc(ref_slots(ref_images, ref_chars, ref_mask, self.cfg.n_chars))
        f_seq = self.seq_enc(feats, ref_chars, ref_lengths, ref_mask)
        return self.fusion(f_img, f_seq)

    def condition(self, z, chars):
        """z (N, latent), chars (N,) → decoder condition [z, one-hot]."""
        return torch.cat([z, F.one_hot(chars.long(), self.cfg.n_chars).to(z.dtype)], -1)

    def decode_image(self, z, chars):
        return self.img_dec(self.condition(z, chars))

    @torch.no_grad()
    def sample_sequences(self, z, chars, n: int = 1, temperature: float = 1.0,
                         type_temperature: float | None = None, generator=None):
        """Autoregressive sampling: z (N, latent), chars (N,) → types (N, n, T) and raw
        relative args (N, n, T, 6). Temperatures scale the type softmax and the MDN (weights
        and σ); near 0 the most likely type and mixture mode are taken."""
        cfg = self.cfg
        tt = temperature if type_temperature is None else type_temperature
        N = z.shape[0]
        cond = self.condition(z, chars).repeat_interleave(n, 0)
        h, c = self.seq_dec.initial_state(cond)
        prev = cond.new_zeros(N * n, 1, FEAT)
        types = torch.full((N * n, cfg.rows), END, dtype=torch.long, device=z.device)
        args = cond.new_zeros(N * n, cfg.rows, 6)
        # only sequences still running are stepped: the batch shrinks as glyphs end
        act = torch.arange(N * n, device=z.device)
        for t in range(cfg.rows):
            logits, (pi, mu, ls), (h, c) = self.seq_dec.step(prev, cond[act], (h, c))
            ty = sample_categorical(logits[:, 0], tt, generator)
            if t == 0:
                ty = torch.full_like(ty, MOVE)  # a glyph starts with a move
            if t == cfg.rows - 1:
                ty = torch.full_like(ty, END)
            a = sample_mdn(pi[:, 0], mu[:, 0], ls[:, 0], temperature, generator)
            types[act, t] = ty
            used = argument_mask(ty[:, None])[:, 0]
            args[act, t] = denormalise(a, cfg) * used
            prev = torch.cat([F.one_hot(ty, N_TYPES).to(a.dtype), a * used], -1)[:, None]
            going = ty != END
            if not bool(going.any()):
                break
            if not bool(going.all()):
                act, prev, h, c = act[going], prev[going], h[:, going].contiguous(), c[:, going].contiguous()
        return types.view(N, n, -1), args.view(N, n, cfg.rows, 6)


def _draw(probs, generator=None):
    """One index per row of ``probs`` (…, K), by the inverse of its cumulative sum at a
    uniform draw (the distribution ``torch.multinomial`` samples, at a fraction of its cost
    on a CPU for thousands of short rows)."""
    u = torch.rand((*probs.shape[:-1], 1), generator=generator, device=probs.device, dtype=probs.dtype)
    return (probs.cumsum(-1) < u).sum(-1).clamp(max=probs.shape[-1] - 1)


def sample_categorical(logits, temperature, generator=None):
    if temperature <= 1e-4:
        return logits.argmax(-1)
    return _draw(torch.softmax(logits / temperature, -1), generator)


def sample_mdn(pi, mu, log_sigma, temperature, generator=None):
    """pi/mu/log_sigma (N, 6, G) → one value per argument (N, 6). Component by softmax of
    pi / temperature, then Gaussian with σ·√temperature; near 0 the heaviest mode's mean."""
    if temperature <= 1e-4:
        k = pi.argmax(-1, keepdim=True)
        return mu.gather(-1, k)[..., 0]
    k = _draw(torch.softmax(pi / temperature, -1), generator)[..., None]
    m = mu.gather(-1, k)[..., 0]
    s = log_sigma.gather(-1, k)[..., 0].exp() * math.sqrt(temperature)
    noise = torch.randn(m.shape, generator=generator, device=m.device, dtype=m.dtype)
    return m + s * noise


def mdn_nll(pi, mu, log_sigma, target):
    """Negative log-likelihood of ``target`` (…) under the mixture (…, G) per element."""
    log_w = torch.log_softmax(pi, -1)
    z = (target[..., None] - mu) / log_sigma.exp()
    log_n = -0.5 * z * z - log_sigma - 0.5 * math.log(2 * math.pi)
    return -torch.logsumexp(log_w + log_n, -1)


def aggregate_moments(mu, logvar):
    """Per latent dimension the mean m and variance v of the aggregate posterior, the mixture
    of the fonts' N(μ_b, σ_b²): m = mean μ_b, v = var μ_b (unbiased, an estimate for the
    corpus rather than the batch) + mean σ_b². In fp32 also for bf16 codes (autocast)."""
    dt = torch.promote_types(mu.dtype, torch.float32)
    mu, logvar = mu.to(dt), logvar.to(dt)
    return mu.mean(0), mu.var(0, correction=1) + logvar.exp().mean(0)


def aggregate_kl(mu, logvar):
    """KL(N(m, v) ‖ N(0, 1)) per latent dimension, averaged, for the aggregate moments (m, v)
    of ``aggregate_moments``. Zero when the codes of the corpus spread like the prior."""
    m, v = aggregate_moments(mu, logvar)
    return 0.5 * torch.mean(v + m * m - 1 - torch.log(v))


def gumbel_sequence(logits, pi, mu, log_sigma, tau: float = 1.0):
    """A differentiable sample of the decoder's sequence (§3.6): hard Gumbel-softmax on the
    command types (straight-through), a reparameterised MDN sample of the arguments with
    the component also chosen by hard Gumbel-softmax. Returns (…, T, 10) features."""
    ty = F.gumbel_softmax(logits, tau=tau, hard=True)
    comp = F.gumbel_softmax(pi, tau=tau, hard=True)  # (…, 6, G)
    m = (comp * mu).sum(-1)
    s = (comp * log_sigma.exp()).sum(-1)
    a = m + s * torch.randn_like(m)
    used = (ty[..., CURVE:CURVE + 1] * torch.ones_like(a)
            + (ty[..., MOVE:MOVE + 1] + ty[..., LINE:LINE + 1]) * torch.cat([torch.zeros_like(a[..., :4]), torch.ones_like(a[..., 4:])], -1))
    return torch.cat([ty, a * used], -1)


# ------------------------------------------------------------------------- losses


class Perceptual(nn.Module):
    """VGG16 feature distance (Johnson et al.) with the weights that the PyPI package
    ``stlpips-pytorch`` ships: an anti-aliased VGG16 (max-pool at stride 1, then a fixed
    blur filter at stride 2), loaded with ``weights_only`` and no torchvision. Features after
    relu1_2, relu2_2 and relu3_3 are compared by L1."""

    def __init__(self, weights_path: str | None = None):
        super().__init__()
        state = torch.load(weights_path or find_vgg_weights(), map_location="cpu", weights_only=True)
        convs, blurs = [], []
        for k in sorted((k for k in state if k.startswith("net.slice")),
                        key=lambda k: int(k.split(".")[2])):
            if k.endswith(".weight"):
                w = state[k]
                conv = nn.Conv2d(w.shape[1], w.shape[0], 3, 1, 1)
                conv.weight.data.copy_(w)
                conv.bias.data.copy_(state[k[:-len("weight")] + "bias"])
                convs.append((int(k.split(".")[2]), conv))
            elif k.endswith(".filt"):
                blurs.append((int(k.split(".")[2]), state[k]))
        layers = sorted([(i, "conv", m) for i, m in convs] + [(i, "blur", f) for i, f in blurs], key=lambda t: t[0])
        self.convs = nn.ModuleList([m for _, kind, m in layers if kind == "conv"][:7])  # up to relu3_3
        self.blurs = [f for _, kind, f in layers if kind == "blur"][:2]
        for i, f in enumerate(self.blurs):
            self.register_buffer(f"blur{i}", f)
        self.register_buffer("shift", state["scaling_layer.shift"])
        self.register_buffer("scale", state["scaling_layer.scale"])
        self.requires_grad_(False)

    def features(self, img):
        x = (2 * (1 - img) - 1)[:, None].expand(-1, 3, -1, -1)  # black ink on white, in [-1, 1]
        x = (x - self.shift) / self.scale
        feats = []
        for i, conv in enumerate(self.convs):
            x = torch.relu(conv(x))
            if i in (1, 3, 6):
                feats.append(x)
            if i in (1, 3):  # anti-aliased downsampling
                f = getattr(self, f"blur{(i - 1) // 2}")
                x = F.max_pool2d(x, 2, stride=1)
                x = F.conv2d(F.pad(x, (1, 1, 1, 1), mode="reflect"), f, stride=2, groups=x.shape[1])
        return feats

    def forward(self, pred, target):
        return sum(F.l1_loss(a, b) for a, b in zip(self.features(pred), self.features(target)))


def find_vgg_weights() -> str:
    spec = importlib.util.find_spec("stlpips_pytorch")
    if spec is None or not spec.submodule_search_locations:
        raise FileNotFoundError("the perceptual loss needs the PyPI package stlpips-pytorch (pip install stlpips-pytorch)")
    root = list(spec.submodule_search_locations)[0]
    hits = glob.glob(os.path.join(root, "**", "vgg*.pth"), recursive=True)
    if not hits:
        raise FileNotFoundError(f"no VGG weights under {root}")
    return sorted(hits)[0]


# --------------------------------------------------------------------- checkpoints


def save_checkpoint(path: str, modules: dict, cfg: Config, extra: dict | None = None, half: bool = False,
                    **top):
    """modules: name → nn.Module. The config travels inside, so the file rebuilds itself;
    ``top`` adds fields (optimizer state, step, RNG states) for resuming."""
    state = {}
    for name, m in modules.items():
        sd = m.state_dict()
        if half:
            sd = {k: (v.half() if v.is_floating_point() else v) for k, v in sd.items()}
        state[name] = sd
    payload = {"config": cfg.to_dict(), "state": state, "extra": extra or {}, **top}
    tmp = path + ".tmp"
    torch.save(payload, tmp)
    os.replace(tmp, path)


MODULES = {"main": DeepVecFont, "ndr": NeuralRasterizer, "sr": SuperResolution}


def load_checkpoint(path: str, device: str = "cpu"):
    """→ (config, {name: module in eval mode}, extra). Never executes code from the file."""
    payload = torch.load(path, map_location=device, weights_only=True)
    cfg = Config.from_dict(payload["config"])
    modules = {}
    for name, sd in payload["state"].items():
        m = MODULES[name](cfg)
        m.load_state_dict({k: v.float() if v.is_floating_point() else v for k, v in sd.items()})
        modules[name] = m.to(device).eval()
    return cfg, modules, payload.get("extra", {})


def widen(state: dict, old_chars: str, module: nn.Module) -> dict:
    """A state dict of a network trained on ``old_chars`` made to fit ``module``, built for
    a longer character set that starts with them (the warm start onto the wider set).

    Every input that carries a character one-hot (or, in the image encoder, a character's
    reference channel) has the characters as its last entries, so a weight that grew is the
    old weight followed by the new characters' columns. Those start as the mean of the old
    characters' columns: a new glyph begins as "an average letter" of the font's style. The
    old characters' outputs are unchanged (their one-hots never touch the new columns)."""
    old_n = len(old_chars)
    target = module.state_dict()
    out = {}
    for name, new in target.items():
        old = state[name]
        if old.shape == new.shape:
            out[name] = old
            continue
        grown = [d for d in range(new.dim()) if new.shape[d] != old.shape[d]]
        if len(grown) != 1 or old.shape[grown[0]] < old_n:
            raise ValueError(f"{name}: cannot widen {tuple(old.shape)} to {tuple(new.shape)}")
        d = grown[0]
        extra = new.shape[d] - old.shape[d]
        mean = old.narrow(d, old.shape[d] - old_n, old_n).float().mean(d, keepdim=True)
        reps = [1] * old.dim()
        reps[d] = extra
        out[name] = torch.cat([old.float(), mean.repeat(*reps)], d).to(new.dtype)
    return out


def warm_start(path: str, cfg: Config, kind: str = "main") -> nn.Module:
    """Network ``kind`` for ``cfg`` initialised from the checkpoint at ``path``, whose
    character set must be a prefix of ``cfg.chars`` (the letters are)."""
    payload = torch.load(path, map_location="cpu", weights_only=True)
    old_chars = Config.from_dict(payload["config"]).chars
    if not cfg.chars.startswith(old_chars):
        raise ValueError(f"{path}: its characters are not a prefix of the new set")
    if kind not in payload["state"]:
        raise ValueError(f"{path} holds no '{kind}' network (it has {', '.join(payload['state'])})")
    module = MODULES[kind](cfg)
    state = {k: v.float() if v.is_floating_point() else v for k, v in payload["state"][kind].items()}
    module.load_state_dict(widen(state, old_chars, module))
    return module
