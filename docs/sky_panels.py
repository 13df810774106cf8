"""Puts transparent renders side by side over a sky colour, each with a caption.

/usr/bin/python3 sky_panels.py OUT.png IMG1 CAPTION1 [IMG2 CAPTION2 ...]
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

SKY = "#6b8cc7"


def main():
    out, rest = sys.argv[1], sys.argv[2:]
    pairs = list(zip(rest[0::2], rest[1::2]))
    images = [mpimg.imread(path) for path, _ in pairs]
    width = sum(4.0 * image.shape[1] / image.shape[0] for image in images)  # wide renders stay wide
    fig, axes = plt.subplots(1, len(pairs), figsize=(width, 4.3), squeeze=False,
                             gridspec_kw={"width_ratios": [i.shape[1] / i.shape[0] for i in images]})
    for ax, image, (_, caption) in zip(axes[0], images, pairs):
        ax.set_facecolor(SKY)
        ax.imshow(image)
        ax.set_title(caption, fontsize=11, color="white")
        ax.set_xticks([])
        ax.set_yticks([])
        for spine in ax.spines.values():
            spine.set_visible(False)
    fig.patch.set_facecolor(SKY)
    fig.tight_layout()
    fig.savefig(out, dpi=80, facecolor=SKY)


main()
