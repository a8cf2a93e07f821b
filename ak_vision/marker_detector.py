"""Find the red and blue hat discs in an RGB image and judge each one: ok, missing, partly hidden,
not a disc, or ambiguous.

Pipeline per colour: seed mask on every 2nd pixel (colour_segmentation), dilated and labelled into
8-connected regions (scipy.ndimage; OpenCV was no faster here) -> in each region, full-resolution
seeds and components -> sub-pixel measurement (blob_measurement) -> sanity checks against the disc
the camera should see at marker_height at that pixel: soft area / expected area, and the shape of
the second moments mapped back to the marker plane (a full disc is isotropic there). Exactly one
plausible blob per colour is required; nothing is guessed. When both discs pass, their areas are
compared with each other as a second occlusion check (occlusion module).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.ndimage import find_objects, label

from .blob_measurement import RING_MARGIN, BlobMeasurement, dilate3, measure_blob
from .camera_model import PinholeCamera
from .colour_segmentation import BLUE, RED, ColourSpec, seed_mask
from .markers import MarkerGeometry
from .occlusion import ABSOLUTE_DEADBAND, PAIR_DEADBAND, missing_fraction, occlusion_std, pair_ratios

OK = "ok"
MISSING = "missing"
PARTLY_HIDDEN = "partly_hidden"
NOT_A_DISC = "not_a_disc"
AMBIGUOUS = "ambiguous"
EIGHT_CONNECTED = np.ones((3, 3), bool)


@dataclass(frozen=True)
class BlobChecks:
    """Acceptance limits of a disc blob (ratios to the expected disc at marker_height)."""
    speckle_area_ratio: float = 0.15   # smaller blobs are ignored as noise or glints
    min_area_ratio: float = 0.75       # below: partly hidden
    max_area_ratio: float = 1.5        # above: not the disc (or a much lower/higher one)
    max_elongation: float = 1.3        # sqrt of the moment eigenvalue ratio on the marker plane
    max_moment_radius_ratio: float = 1.3  # 2 sqrt(mean moment eigenvalue) / disc radius

    def __post_init__(self) -> None:
        if not 0.0 <= self.speckle_area_ratio < self.min_area_ratio < 1.0 < self.max_area_ratio:
            raise ValueError("area ratios must satisfy 0 <= speckle_area_ratio < min_area_ratio < 1 < "
                             f"max_area_ratio, got {self.speckle_area_ratio}, {self.min_area_ratio}, "
                             f"{self.max_area_ratio}")
        if self.max_elongation < 1.0 or self.max_moment_radius_ratio < 1.0:
            raise ValueError("max_elongation and max_moment_radius_ratio must be >= 1")


@dataclass(frozen=True)
class DiscBlob:
    colour: str
    status: str                 # OK, PARTLY_HIDDEN or NOT_A_DISC
    measurement: BlobMeasurement
    expected_area: float        # px^2
    expected_radius: float      # px
    area_ratio: float           # soft area / expected area
    elongation: float
    covariance: np.ndarray      # 2x2 px^2: measurement covariance + occlusion inflation
    hidden_fraction: float = 0.0  # area fraction taken as hidden (occlusion module)

    @property
    def centroid(self) -> np.ndarray:
        return self.measurement.centroid


@dataclass(frozen=True)
class ColourDetection:
    colour: str
    status: str                 # OK, MISSING, PARTLY_HIDDEN, NOT_A_DISC, AMBIGUOUS
    blob: DiscBlob | None       # the accepted blob when status == OK
    candidates: tuple[DiscBlob, ...] = field(default_factory=tuple)
    detail: str = ""


@dataclass(frozen=True)
class MarkerDetection:
    red: ColourDetection
    blue: ColourDetection

    @property
    def ok(self) -> bool:
        return self.red.status == OK and self.blue.status == OK


class MarkerDetector:
    def __init__(self, camera: PinholeCamera, geometry: MarkerGeometry,
                 checks: BlobChecks = BlobChecks(), red: ColourSpec = RED, blue: ColourSpec = BLUE):
        self.camera = camera
        self.geometry = geometry
        self.checks = checks
        self.specs = (red, blue)
        # Conservative lower bound of the expected disc area anywhere in the image, to drop specks early.
        smallest = self._smallest_expected_area()
        self._min_pixels = max(3, int(checks.speckle_area_ratio * smallest))
        # Search on every 2nd pixel when the smallest disc still spans >= 4 px radius there.
        self._stride = 2 if math.sqrt(smallest / math.pi) >= 4.0 else 1

    def detect(self, rgb: np.ndarray) -> MarkerDetection:
        intr = self.camera.intrinsics
        if not isinstance(rgb, np.ndarray) or rgb.dtype != np.uint8 or rgb.shape != (intr.height, intr.width, 3):
            shape = getattr(rgb, "shape", None)
            dtype = getattr(rgb, "dtype", None)
            raise ValueError(f"rgb must be a uint8 array of shape ({intr.height}, {intr.width}, 3), "
                             f"got shape {shape} dtype {dtype}")
        red, blue = (self._detect_colour(rgb, spec) for spec in self.specs)
        if red.status == OK and blue.status == OK:
            red, blue = self._compare_pair(red, blue)
        return MarkerDetection(red, blue)

    def _compare_pair(self, red: ColourDetection, blue: ColourDetection) -> tuple[ColourDetection, ColourDetection]:
        """Second occlusion check: each disc's area against the other's (same camera, same renderer)."""
        r, b = red.blob, blue.blob
        rel = pair_ratios(r.measurement.area, r.expected_area, b.measurement.area, b.expected_area)
        out = []
        for det, blob, ratio in ((red, r, rel[0]), (blue, b, rel[1])):
            if ratio < self.checks.min_area_ratio:
                out.append(ColourDetection(det.colour, PARTLY_HIDDEN, None, det.candidates,
                                           f"{det.colour} disc partly hidden: area {ratio:.0%} of the other disc's"))
                continue
            f = max(blob.hidden_fraction, missing_fraction(ratio, PAIR_DEADBAND))
            if f > blob.hidden_fraction:
                cov = blob.measurement.covariance + occlusion_std(f, blob.expected_radius) ** 2 * np.eye(2)
                blob = replace(blob, covariance=cov, hidden_fraction=f)
                det = replace(det, blob=blob)
            out.append(det)
        return out[0], out[1]

    def _detect_colour(self, rgb: np.ndarray, spec: ColourSpec) -> ColourDetection:
        step = self._stride
        # Dilation joins coarse pieces of one disc, so each disc is measured once, whole.
        coarse = dilate3(seed_mask(rgb[::step, ::step], spec))
        labels, _ = label(coarse, structure=EIGHT_CONNECTED)
        height, width = rgb.shape[:2]
        pad = step + RING_MARGIN
        blobs: list[DiscBlob] = []
        for rows, cols in find_objects(labels):
            u0, v0 = max(cols.start * step - pad, 0), max(rows.start * step - pad, 0)
            u1, v1 = min(cols.stop * step + pad, width), min(rows.stop * step + pad, height)
            patch = rgb[v0:v1, u0:u1]
            fine, n = label(seed_mask(patch, spec), structure=EIGHT_CONNECTED)
            sizes = np.bincount(fine.ravel(), minlength=n + 1)
            for j in range(1, n + 1):
                if sizes[j] < self._min_pixels:
                    continue
                meas = measure_blob(patch, fine == j, (u0, v0), (height, width), spec)
                if any(np.linalg.norm(b.centroid - meas.centroid) < 0.5 for b in blobs):
                    continue  # the same blob seen from an overlapping region
                blob = self._judge(spec.name, meas)
                if blob is not None:
                    blobs.append(blob)
        return _summarise(spec.name, blobs)

    def _expected_area_at(self, uv: np.ndarray) -> tuple[float, np.ndarray]:
        jac = self.camera.plane_to_image_jacobian(uv, self.geometry.marker_height)
        return self.geometry.disc_area * abs(float(np.linalg.det(jac))), jac

    def _smallest_expected_area(self) -> float:
        """Expected disc area at the image corner farthest from the camera; 0 if a corner sees the horizon."""
        i = self.camera.intrinsics
        corners = np.array([[0, 0], [i.width - 1, 0], [0, i.height - 1], [i.width - 1, i.height - 1]], float)
        try:
            return min(self._expected_area_at(c)[0] for c in corners)
        except ValueError:   # the ray misses the marker plane: discs get arbitrarily small there
            return 0.0

    def _judge(self, colour: str, m: BlobMeasurement) -> DiscBlob | None:
        expected, jac = self._expected_area_at(m.centroid)
        ratio = m.area / expected
        c = self.checks
        if ratio < c.speckle_area_ratio:
            return None
        # Moments mapped onto the marker plane: a full disc of radius R gives (R^2 / 4) I there.
        jinv = np.linalg.inv(jac)
        plane_moments = jinv @ m.moments @ jinv.T
        eig = np.clip(np.linalg.eigvalsh(plane_moments), 1e-12, None)
        elongation = math.sqrt(eig[1] / eig[0])
        moment_radius = 2.0 * math.sqrt(eig.mean())
        radius_px = math.sqrt(expected / math.pi)
        if ratio > c.max_area_ratio or moment_radius > c.max_moment_radius_ratio * self.geometry.disc_radius:
            status = NOT_A_DISC
        elif ratio < c.min_area_ratio or m.touches_border:
            status = PARTLY_HIDDEN
        elif elongation > c.max_elongation:
            status = PARTLY_HIDDEN
        else:
            status = OK
        f = missing_fraction(ratio, ABSOLUTE_DEADBAND)
        cov = m.covariance + occlusion_std(f, radius_px) ** 2 * np.eye(2)
        return DiscBlob(colour, status, m, expected, radius_px, ratio, elongation, cov, f)


def _summarise(colour: str, blobs: list[DiscBlob]) -> ColourDetection:
    good = [b for b in blobs if b.status == OK]
    cands = tuple(blobs)
    if len(good) == 1:
        return ColourDetection(colour, OK, good[0], cands, "")
    if len(good) > 1:
        where = ", ".join(f"({b.centroid[0]:.1f}, {b.centroid[1]:.1f})" for b in good)
        return ColourDetection(colour, AMBIGUOUS, None, cands, f"{len(good)} plausible {colour} discs at {where} px")
    partial = [b for b in blobs if b.status == PARTLY_HIDDEN]
    if partial:
        b = max(partial, key=lambda x: x.area_ratio)
        why = "touches the image border" if b.measurement.touches_border else \
            f"area {b.area_ratio:.0%} of expected, elongation {b.elongation:.2f}"
        return ColourDetection(colour, PARTLY_HIDDEN, None, cands, f"{colour} disc partly hidden: {why}")
    if blobs:
        b = max(blobs, key=lambda x: x.area_ratio)
        return ColourDetection(colour, NOT_A_DISC, None, cands,
                               f"{colour} blob is not the disc: area {b.area_ratio:.0%} of expected")
    return ColourDetection(colour, MISSING, None, cands, f"no {colour} disc in the image")
