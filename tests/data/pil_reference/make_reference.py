# Regenerates the Pillow reference arrays used by tests/io/pil_resize_test.cpp.
# Needs Debian's python3-pil (Pillow 9.4) and python3-numpy; run from this folder.
import numpy as np
import PIL
from PIL import Image


def source_image(width, height, seed):
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:height, 0:width]
    smooth = np.stack([np.sin(x / 7.0 + c) * np.cos(y / 5.0 - c) for c in range(3)], axis=-1)
    noise = rng.integers(0, 256, size=(height, width, 3))
    image = 0.6 * (smooth * 0.5 + 0.5) * 255 + 0.4 * noise
    return np.clip(image, 0, 255).astype(np.uint8)


def official_preprocess(img, size, patch=14):
    # R3/utils/input_io.load_images for size != 224, square_ok=False.
    scale = size / max(img.size)
    new_size = tuple(int(round(x * scale)) for x in img.size)
    img = img.resize(new_size, Image.LANCZOS if scale < 1 else Image.BICUBIC)
    w, h = img.size
    cx, cy = w // 2, h // 2
    halfw = ((2 * cx) // patch) * patch // 2
    halfh = ((2 * cy) // patch) * patch // 2
    if w == h:
        halfh = 3 * halfw / 4
    return img.crop((cx - halfw, cy - halfh, cx + halfw, cy + halfh))


src = source_image(97, 61, 0)
np.save("src_97x61.npy", src)
im = Image.fromarray(src)
np.save("lanczos_50x31.npy", np.asarray(im.resize((50, 31), Image.LANCZOS)))
np.save("bicubic_130x83.npy", np.asarray(im.resize((130, 83), Image.BICUBIC)))
np.save("bilinear_64x40.npy", np.asarray(im.resize((64, 40), Image.BILINEAR)))
np.save("lanczos_97x30.npy", np.asarray(im.resize((97, 30), Image.LANCZOS)))  # vertical only
np.save("nearest_41x77.npy", np.asarray(im.resize((41, 77), Image.NEAREST)))

for (w, h, seed) in [(200, 150, 1), (90, 60, 2), (100, 100, 3), (189, 107, 4)]:
    src = source_image(w, h, seed)
    np.save(f"pre_src_{w}x{h}.npy", src)
    out = np.asarray(official_preprocess(Image.fromarray(src), 126))
    np.save(f"pre_out_{w}x{h}.npy", out)

# The official float32 normalisation chain of one preprocessed image.
x = np.load("pre_out_200x150.npy").astype(np.float32) / np.float32(255)
x = (x - np.float32(0.5)) / np.float32(0.5)
x = (x + np.float32(1.0)) / np.float32(2.0)
mean = np.array([0.485, 0.456, 0.406], dtype=np.float32)
std = np.array([0.229, 0.224, 0.225], dtype=np.float32)
x = (x - mean) / std
np.save("normalized_200x150.npy", np.ascontiguousarray(x.transpose(2, 0, 1)))
print("Pillow", PIL.__version__)
