"""From a micrograph to a table of centres, as an experimenter would: draw a
deposit's particles as a bright-field-like micrograph (0.1 um per pixel, a
Gaussian spot per particle, a little noise), locate them with trackpy
(the community's standard locator), and write trackpy's table as pandas
writes it. `deposit analyse TABLE --pixel-um 0.1 --radius-um R` then
measures it.

Usage: python3 locate.py PARTICLES_CSV TABLE_CSV [MICROGRAPH_PNG]
(PARTICLES_CSV: x_um, y_um and radius_um columns, e.g. a run's
particles-0.csv; needs numpy, pandas and trackpy, and imageio for the PNG.)
"""

import sys

import numpy as np
import pandas as pd
import trackpy

PIXEL_UM = 0.1


def micrograph(x, y, radius, margin):
    """One Gaussian spot of sigma = 0.4 radius per particle on a square
    image of side 2 margin centred on the origin, plus noise."""
    side = int(np.ceil(2 * margin / PIXEL_UM))
    image = np.zeros((side, side))
    sigma = 0.4 * radius / PIXEL_UM
    reach = int(np.ceil(4 * sigma))
    for px, py in zip((x + margin) / PIXEL_UM, (y + margin) / PIXEL_UM):
        cx, cy = int(round(px)), int(round(py))
        xs = np.arange(cx - reach, cx + reach + 1)
        ys = np.arange(cy - reach, cy + reach + 1)
        gx = np.exp(-((xs - px) ** 2) / (2 * sigma**2))
        gy = np.exp(-((ys - py) ** 2) / (2 * sigma**2))
        image[ys[0] : ys[-1] + 1, xs[0] : xs[-1] + 1] += np.outer(gy, gx)
    image += np.random.default_rng(5).normal(0.0, 0.02, image.shape)
    return image


def main(particles, table, picture=None):
    deposit = pd.read_csv(particles)
    radius = float(deposit["radius_um"].iloc[0])
    margin = 1.1 * float(np.hypot(deposit["x_um"], deposit["y_um"]).max() + radius)
    image = micrograph(deposit["x_um"].to_numpy(), deposit["y_um"].to_numpy(), radius, margin)
    diameter = int(2 * radius / PIXEL_UM) | 1  # odd, as trackpy wants
    located = trackpy.locate(image, diameter, separation=diameter - 3, minmass=1.0, preprocess=False)
    located["frame"] = 0
    located.to_csv(table)
    print(f"{len(located)} particles located in a {image.shape[0]} px micrograph; "
          f"the deposit's centre is at ({margin}, {margin}) um in the table's frame")
    if picture:
        import imageio.v3 as iio

        scaled = np.clip(255 * image / image.max(), 0, 255).astype(np.uint8)
        iio.imwrite(picture, 255 - scaled)


if __name__ == "__main__":
    main(*sys.argv[1:4])
