"""Latent cache: a dataset's frames encoded once by a VQ-VAE, stored beside the dataset.

One safetensors file per encoder, in `<dataset root>.latents/latents-<hash[:16]>.safetensors`,
holding the code indices of every frame (int16, (N, 12, 12)), the frame and episode index of
each row (aligned with the dataset's `index` column, row i = frame i), and the codebook, so
the continuous latent z = codebook[codes] (720 floats) costs no encoder pass. The metadata
records the encoder's hash (`VQVAEPolicy.encoder_hash()`): loading with another encoder is an
error naming both hashes, and frames appended to the dataset since are encoded on `update`.
Used by PixelCNN training (pairs (codes of x_0, codes of x_t) per episode) and by RL (z per frame).
"""

from __future__ import annotations

import logging
import os
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import torch
from safetensors import safe_open
from safetensors.torch import save_file
from torch import Tensor
from tqdm import tqdm

from val_lerobot.constants import LATENT_CODES_0, LATENT_CODES_T
from val_lerobot.errors import UserError

log = logging.getLogger(__name__)

FORMAT_VERSION = "1"


def cache_dir_for(dataset_root: str | Path) -> Path:
    """The folder beside the dataset that holds its latent caches: `<root>.latents`."""
    root = Path(dataset_root)
    return root.with_name(root.name + ".latents")


def cache_path_for(dataset_root: str | Path, encoder_hash: str) -> Path:
    return cache_dir_for(dataset_root) / f"latents-{encoder_hash[:16]}.safetensors"


@dataclass
class LatentCache:
    """Code indices of every frame of a dataset, with what is needed to turn them into z."""

    codes: Tensor
    """(N, G, G) int64 code indices; row i is the dataset frame with `index` i."""
    episode_index: Tensor
    """(N,) int64 episode of each frame."""
    frame_index: Tensor
    """(N,) int64 frame index within its episode."""
    codebook: Tensor
    """(K, D) float32 codebook of the encoder."""
    encoder_hash: str
    image_key: str
    path: Path | None = None

    def __len__(self) -> int:
        return self.codes.shape[0]

    def z(self, rows: Tensor | slice | None = None) -> Tensor:
        """Continuous latents (n, D*G*G) of `rows` (default all), channel-first like VQVAEPolicy.encode."""
        codes = self.codes if rows is None else self.codes[rows]
        return self.codebook[codes].permute(0, 3, 1, 2).flatten(1)

    def first_frame_rows(self) -> Tensor:
        """(N,) row of the first frame of each row's episode."""
        rows = torch.arange(len(self))
        first = torch.full((int(self.episode_index.max()) + 1,), len(self), dtype=torch.long)
        first.scatter_reduce_(0, self.episode_index, rows, reduce="amin")
        return first[self.episode_index]

    def pixelcnn_pairs(self, rows: Tensor) -> dict[str, Tensor]:
        """A PixelCNN batch for target frames `rows`: each with its episode's first frame."""
        first = self.first_frame_rows()[rows]
        return {LATENT_CODES_0: self.codes[first], LATENT_CODES_T: self.codes[rows]}


def _read(path: Path) -> tuple[dict[str, Tensor], dict[str, str]]:
    try:
        with safe_open(str(path), framework="pt") as f:
            meta = f.metadata() or {}
            tensors = {k: f.get_tensor(k) for k in f.keys()}
    except Exception as e:  # safetensors raises several types for a damaged file
        raise UserError(f"latent cache {path} cannot be read ({e}); delete it to rebuild") from e
    if meta.get("format_version") != FORMAT_VERSION:
        raise UserError(f"latent cache {path} has format {meta.get('format_version')!r}; expected {FORMAT_VERSION}")
    return tensors, meta


def _save_atomic(path: Path, tensors: dict[str, Tensor], metadata: dict[str, str]) -> None:
    """safetensors file written under a temporary name beside `path`, then renamed into place."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=".safetensors", dir=path.parent)
    os.close(fd)
    try:
        save_file(tensors, tmp, metadata=metadata)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _write(path: Path, cache: LatentCache, num_frames: int) -> None:
    _save_atomic(
        path,
        {
            "codes": cache.codes.to(torch.int16).contiguous(),
            "episode_index": cache.episode_index.contiguous(),
            "frame_index": cache.frame_index.contiguous(),
            "codebook": cache.codebook.float().contiguous(),
        },
        {
            "format_version": FORMAT_VERSION,
            "encoder_hash": cache.encoder_hash,
            "image_key": cache.image_key,
            "num_frames": str(num_frames),
        },
    )


def _encode_frames(dataset, vqvae, image_key: str, start: int, batch_size: int, num_workers: int):
    """Encode frames start..N-1 of a LeRobotDataset -> (codes, episode_index, frame_index)."""
    from torch.utils.data import DataLoader, Subset

    subset = Subset(dataset, range(start, len(dataset)))
    loader = DataLoader(subset, batch_size=batch_size, num_workers=num_workers, shuffle=False)
    codes, ep, fr = [], [], []
    for batch in tqdm(loader, desc="encoding frames", unit="batch", leave=False):
        codes.append(vqvae.encode_indices(batch[image_key]).cpu())
        ep.append(batch["episode_index"].long().view(-1))
        fr.append(batch["frame_index"].long().view(-1))
    return torch.cat(codes), torch.cat(ep), torch.cat(fr)


def _encode_images(frames, vqvae, start: int, batch_size: int):
    """Encode rows start..N-1 of an in-memory FrameTable -> (codes, episode_index, frame_index).

    Twice as fast as reading the frames back through LeRobotDataset (docs/benchmarks.md): no
    per-frame __getitem__, the uint8 frames go to the encoder a batch at a time."""
    codes = [vqvae.encode_indices(torch.from_numpy(frames.images[i : i + batch_size])).cpu()
             for i in tqdm(range(start, len(frames), batch_size), desc="encoding frames", unit="batch", leave=False)]
    return (torch.cat(codes), torch.from_numpy(frames.episode_index[start:]).long(),
            torch.from_numpy(frames.frame_index[start:]).long())


def _open(dataset_root: Path, image_key: str):
    from val_lerobot.datasets.open import open_dataset

    ds = open_dataset(dataset_root)
    if image_key not in ds.meta.features:
        cams = [k for k, f in ds.meta.features.items() if f.get("dtype") in ("image", "video")]
        raise UserError(
            f"dataset {dataset_root} has no camera key '{image_key}' (its cameras: {cams}); "
            "expected the key the VQ-VAE was trained on (config image_key)"
        )
    return ds


def load_latent_cache(dataset_root: str | Path, vqvae, *, check_frames: bool = True) -> LatentCache:
    """The cache of `dataset_root` for this encoder; UserError if missing, stale or foreign."""
    dataset_root = Path(dataset_root)
    h = vqvae.encoder_hash()
    path = cache_path_for(dataset_root, h)
    if not path.is_file():
        others = sorted(cache_dir_for(dataset_root).glob("latents-*.safetensors"))
        hint = f" (caches there were built by other encoders: {[p.name for p in others]})" if others else ""
        raise UserError(f"no latent cache for encoder {h[:16]} at {path}{hint}; build it with build_latent_cache")
    tensors, meta = _read(path)
    if meta.get("encoder_hash") != h:
        raise UserError(
            f"latent cache {path} was built by encoder {meta.get('encoder_hash', '?')[:16]}, "
            f"not by this one ({h[:16]}): rebuild it"
        )
    if meta.get("image_key") != vqvae.config.image_key:
        raise UserError(
            f"latent cache {path} encodes '{meta.get('image_key')}'; this encoder reads '{vqvae.config.image_key}'"
        )
    cache = LatentCache(
        codes=tensors["codes"].long(),
        episode_index=tensors["episode_index"],
        frame_index=tensors["frame_index"],
        codebook=tensors["codebook"],
        encoder_hash=h,
        image_key=meta["image_key"],
        path=path,
    )
    if check_frames:
        from val_lerobot.datasets.open import check_dataset_root

        total = int(check_dataset_root(dataset_root).get("total_frames", len(cache)))
        if total != len(cache):
            raise UserError(
                f"latent cache {path} covers {len(cache)} frames but dataset {dataset_root} has {total}: "
                "call build_latent_cache (it encodes only the new frames)"
            )
    return cache


def build_latent_cache(
    dataset_root: str | Path, vqvae, *, batch_size: int = 256, num_workers: int = 0, frames=None
) -> LatentCache:
    """Encode every frame not yet cached for this encoder; write atomically; return the cache.

    An existing cache of the same encoder whose frames are a prefix of the dataset (episodes
    appended since, e.g. by online fine-tuning) is extended rather than rebuilt. `frames`: the
    dataset already in memory (`load_frames(dataset_root)` with the encoder's camera), encoded
    from there instead of through LeRobotDataset.
    """
    dataset_root = Path(dataset_root)
    image_key = vqvae.config.image_key
    if frames is not None and frames.image_key != image_key:
        raise UserError(f"the frames given hold '{frames.image_key}'; this encoder reads '{image_key}'")
    ds = frames if frames is not None else _open(dataset_root, image_key)
    h = vqvae.encoder_hash()
    path = cache_path_for(dataset_root, h)
    start, old = 0, None
    if path.is_file():
        try:
            old = load_latent_cache(dataset_root, vqvae, check_frames=False)
        except UserError as e:
            log.warning("rebuilding latent cache: %s", e)
            old = None
        if old is not None and len(old) <= len(ds):
            start = len(old)
        else:
            old = None
    if old is not None and start == len(ds):
        return old
    was_training = vqvae.training
    vqvae.eval()
    try:
        if frames is not None:
            codes, ep, fr = _encode_images(frames, vqvae, start, batch_size)
        else:
            codes, ep, fr = _encode_frames(ds, vqvae, image_key, start, batch_size, num_workers)
    finally:
        vqvae.train(was_training)
    if old is not None:
        codes, ep, fr = torch.cat([old.codes, codes]), torch.cat([old.episode_index, ep]), torch.cat([old.frame_index, fr])
    cache = LatentCache(
        codes=codes,
        episode_index=ep,
        frame_index=fr,
        codebook=vqvae.model.quantizer.codebook.weight.detach().float().cpu().clone(),
        encoder_hash=h,
        image_key=image_key,
        path=path,
    )
    _write(path, cache, len(ds))
    log.info("latent cache: %d frames (%d new) -> %s", len(cache), len(ds) - start, path)
    return cache


def cached_z(dataset_root: str | Path, name: str, rows: int, build: Callable[[], Tensor]) -> Tensor:
    """(rows, D) float latents of every frame of a dataset, for an encoder whose latents are not code indices
    (CCRIG's CVAE: the latent of a frame given its episode's first), kept in `<root>.latents/<name>.safetensors`.
    Read when that file holds `rows` rows; otherwise `build()` computes them and they are written atomically
    (runs that build the same file at once write the same tensor; the last rename wins). `name` must identify
    the encoder (its weights' hash), as the code caches' file names do."""
    path = cache_dir_for(dataset_root) / f"{name}.safetensors"
    if path.is_file():
        try:
            with safe_open(str(path), framework="pt") as f:
                z = f.get_tensor("z")
            if z.ndim == 2 and z.shape[0] == rows:
                log.info("latent cache: %d frames read from %s", rows, path)
                return z
            log.info("latent cache %s holds %s latents for %d frames: encoding again", path, tuple(z.shape), rows)
        except Exception as e:  # a cache: damaged or foreign, it is rebuilt
            log.warning("latent cache %s is unreadable (%s: %s): encoding again", path, type(e).__name__, e)
    z = build()
    _save_atomic(path, {"z": z.float().contiguous()}, {"format_version": FORMAT_VERSION, "name": name})
    log.info("latent cache: %d frames -> %s", rows, path)
    return z


def describe(path: str | Path) -> dict:
    """Metadata of a cache file (for `val-dataset info`-style tools)."""
    tensors, meta = _read(Path(path))
    return {**meta, "codes_shape": list(tensors["codes"].shape)}


__all__ = [
    "LatentCache",
    "build_latent_cache",
    "cache_dir_for",
    "cached_z",
    "cache_path_for",
    "describe",
    "load_latent_cache",
]
