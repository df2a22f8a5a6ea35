"""Images in and out. Every image texlab reads becomes H x W x 4 uint8 (row 0 on top), except
where a tool asks for 16-bit grey as it is (height maps); every file it writes is written
atomically (a temporary name in the same folder, then a rename) and never replaces an
existing file unless the caller says `force`."""

from __future__ import annotations

import io
import json
import os
import struct
import tempfile
import warnings
import zlib
from pathlib import Path

import numpy as np
from PIL import Image, ImageOps, UnidentifiedImageError

from app.errors import NoFolder, OutputExists, UsageError, warn

# Pillow's own guard against decompression bombs warns at 89 Mpixels and fails at twice that;
# texlab refuses anything over 64 Mpixels outright (an 8192 x 8192 texture is plenty).
MAX_PIXELS = 64 * 1024 * 1024
ASSETS = Path(__file__).resolve().parents[2] / "assets"


def load_image(path: str | os.PathLike) -> np.ndarray:
    """Read any image Pillow understands as RGBA8, honouring EXIF orientation. Raises
    UsageError with one line naming the file and the reason when it cannot."""
    return _load(Path(path), to_rgba8)


def load_image_keeping_depth(path: str | os.PathLike) -> np.ndarray:
    """As load_image, but 16-bit grey comes back as H x W uint16, all its bits kept."""
    return _load(Path(path), _keeping_16_bit_grey)


def _keeping_16_bit_grey(image: Image.Image) -> np.ndarray:
    if image.mode in ("I;16", "I;16B", "I;16L") or (image.mode == "I" and
                                                     np.asarray(image).max() > 255):
        return np.asarray(image, dtype=np.uint32).clip(0, 65535).astype(np.uint16)
    return to_rgba8(image)


def _load(path: Path, convert) -> np.ndarray:
    data = _read_bytes(path)
    with warnings.catch_warnings():
        warnings.simplefilter("error", Image.DecompressionBombWarning)
        try:
            with Image.open(io.BytesIO(data)) as image:
                _refuse_bombs(path, image)
                image.verify()  # checksums: a damaged PNG would otherwise decode to garbage
            with Image.open(io.BytesIO(data)) as image:
                image.load()
                _say_if_animated(path, image)
                return convert(ImageOps.exif_transpose(image))
        except (Image.DecompressionBombError, Image.DecompressionBombWarning):
            raise UsageError(f"{path}: refused, too many pixels (over {MAX_PIXELS})") from None
        except UnidentifiedImageError:
            raise UsageError(f"{path}: not an image file texlab can read") from None
        except (OSError, SyntaxError, ValueError) as error:
            raise UsageError(f"{path}: broken or truncated image ({error})") from None


def _read_bytes(path: Path) -> bytes:
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise UsageError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise UsageError(f"{path}: is a directory, not an image") from None
    except PermissionError:
        raise UsageError(f"{path}: permission denied") from None
    except OSError as error:
        raise UsageError(f"{path}: cannot read ({error.strerror})") from None
    if not data:
        raise UsageError(f"{path}: empty file (0 bytes)")
    return data


def _say_if_animated(path: Path, image: Image.Image) -> None:
    frames = getattr(image, "n_frames", 1)
    if frames > 1:
        warn(f"{path}: an animation of {frames} frames, its first frame is used")


def fit_to_texture_size(pixels: np.ndarray, largest: int, name: str) -> np.ndarray:
    """`pixels` scaled down (aspect kept, box-filtered) so that neither side exceeds the
    GPU's GL_MAX_TEXTURE_SIZE, with a warning; unchanged when it fits."""
    height, width = pixels.shape[:2]
    if max(width, height) <= largest:
        return pixels
    scale = largest / max(width, height)
    size = (max(1, min(largest, round(width * scale))), max(1, min(largest, round(height * scale))))
    warn(f"{name}: {width}x{height} is over this GPU's GL_MAX_TEXTURE_SIZE ({largest}), "
         f"downscaled to {size[0]}x{size[1]}")
    return np.asarray(Image.fromarray(pixels).resize(size, Image.Resampling.BOX))


def _refuse_bombs(path: Path, image: Image.Image) -> None:
    width, height = image.size
    if width * height > MAX_PIXELS:
        raise UsageError(f"{path}: refused, {width}x{height} is over {MAX_PIXELS} pixels")


def to_rgba8(image: Image.Image) -> np.ndarray:
    """Convert a Pillow image to RGBA8. 16-bit grey keeps its top 8 bits (a true conversion,
    where Pillow's own would clip); palettes with transparency keep it as alpha."""
    if image.mode in ("I;16", "I;16B", "I;16L", "I"):
        grey = np.asarray(image, dtype=np.uint32)
        scale = 257 if image.mode != "I" or grey.max() > 255 else 1
        image = Image.fromarray((grey // scale).clip(0, 255).astype(np.uint8), "L")
    if image.mode == "P" and "transparency" in image.info:
        image = image.convert("RGBA")
    return np.array(image.convert("RGBA"), dtype=np.uint8)


def asset_image(name: str) -> np.ndarray:
    """A shipped texture from assets/textures/ (regenerated by `make assets`)."""
    return load_image(ASSETS / "textures" / f"{name}.png")


def asset_photo(name: str) -> np.ndarray:
    """A shipped photograph from assets/photos/ (see the README there)."""
    return load_image(ASSETS / "photos" / f"{name}.png")


def png_bytes(image: np.ndarray, text: dict[str, str] | None = None) -> bytes:
    """An 8-bit PNG (16-bit: png16_bytes); `text` goes into tEXt chunks (key: value)."""
    if image.dtype == np.uint16:
        return png16_bytes(image)
    from PIL.PngImagePlugin import PngInfo

    info = PngInfo()
    for key, value in (text or {}).items():
        info.add_text(key, value)
    buffer = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(image)).save(buffer, format="PNG", pnginfo=info)
    return buffer.getvalue()


def png16_bytes(image: np.ndarray) -> bytes:
    """A 16-bit grey (H x W) or RGB (H x W x 3) PNG, written directly (Pillow writes 16-bit
    grey only): big-endian samples, each row behind filter byte 0, one zlib stream."""
    height, width = image.shape[:2]
    channels = 1 if image.ndim == 2 else image.shape[2]
    colour_type = {1: 0, 3: 2}[channels]
    samples = np.ascontiguousarray(image, dtype=">u2").reshape(height, width * channels)
    rows = np.concatenate([np.zeros((height, 1), np.uint8), samples.view(np.uint8)], axis=1)

    def chunk(kind: bytes, body: bytes) -> bytes:
        return (struct.pack(">I", len(body)) + kind + body
                + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF))

    header = struct.pack(">IIBBBBB", width, height, 16, colour_type, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
            + chunk(b"IDAT", zlib.compress(rows.tobytes(), 6)) + chunk(b"IEND", b""))


def gif_bytes(pictures: list[np.ndarray], fps: float) -> bytes:
    """Rendered pictures as a looping GIF animation, `fps` frames a second (opaque RGB)."""
    frames = [Image.fromarray(p).convert("RGB") for p in pictures]
    buffer = io.BytesIO()
    frames[0].save(buffer, format="GIF", save_all=True, append_images=frames[1:],
                   duration=round(1000 / fps), loop=0)
    return buffer.getvalue()


def write_png(path: str | os.PathLike, image: np.ndarray, force: bool = False) -> Path:
    return write_bytes(path, png_bytes(image), force)


def write_picture(path: str | os.PathLike, rendered: np.ndarray, force: bool = False,
                  text: dict[str, str] | None = None) -> Path:
    """A rendered picture as the window shows it: opaque RGB. The framebuffer's alpha is
    the blend result too (A = Ap * As ...), but saved, it would punch holes in the picture;
    comparisons check it from the arrays. `text`: PNG text chunks (how to draw it again)."""
    return write_bytes(path, png_bytes(np.ascontiguousarray(rendered[..., :3]), text), force)


def write_json(path: str | os.PathLike, data, force: bool = False) -> Path:
    return write_bytes(path, (json.dumps(data, indent=2) + "\n").encode(), force)


def write_bytes(path: str | os.PathLike, data: bytes, force: bool = False) -> Path:
    """Write `data` to `path` atomically. An existing file is an error unless `force`."""
    path = Path(path)
    if path.exists() and not force:
        raise OutputExists(path)
    if path.is_dir():
        raise UsageError(f"{path}: is a directory")
    folder = path.parent
    if not folder.is_dir():
        raise NoFolder(path)
    handle, temporary = None, None
    try:
        handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", dir=folder)
        with os.fdopen(handle, "wb") as stream:
            handle = None
            stream.write(data)
        os.chmod(temporary, 0o644)
        if force:
            os.replace(temporary, path)
        else:
            os.link(temporary, path)  # unlike a rename, a link never replaces a file
    except FileExistsError:
        raise OutputExists(path) from None
    except OSError as error:
        raise UsageError(f"{path}: cannot write ({error.strerror or error})") from None
    finally:
        if handle is not None:
            os.close(handle)
        if temporary is not None and os.path.exists(temporary):
            os.unlink(temporary)
    return path


def unique_path(folder: str | os.PathLike, stem: str, suffix: str) -> Path:
    """`folder/stem-0001.suffix`, or the first number not taken: screenshots never collide."""
    folder = Path(folder)
    number = 1
    while True:
        candidate = folder / f"{stem}-{number:04d}{suffix}"
        if not candidate.exists():
            return candidate
        number += 1
