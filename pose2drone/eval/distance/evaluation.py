"""The paper's Table I (MAE and MSD per class and on average, cm) and its Fig. 6 (the head-box
area W×H per class and view), drawn with OpenCV. Beside the paper's classes, every distance the
data holds is reported on its own (a collection at 150-400 cm has rows at 350 and 400 cm that
no class holds): no row is left out of the figures."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from pose2drone.eval.distance.dataset import BETWEEN_CLASSES_CM, CLASSES_CM, Dataset, DatasetError
from pose2drone.perception.distance.features import HEAD_AREA, VIEW_COLUMNS
from pose2drone.wording import plural


def _errors(estimate_cm: np.ndarray, truth_cm: np.ndarray, at_cm: float) -> np.ndarray:
    return (estimate_cm - truth_cm)[np.isclose(truth_cm, at_cm)]


def table(estimate_cm: np.ndarray, truth_cm: np.ndarray) -> dict:
    """MAE and MSD (mean signed deviation, estimate − truth) per class (the paper's section),
    their means over the classes present, the same on distances between the classes, the same
    for every distance present (`per_distance`, with its rows), and how many rows got no
    estimate (NaN): every row is in per_distance and `rows`."""
    result: dict = {"mae_cm_per_class": {}, "msd_cm_per_class": {}, "mae_cm_between_classes": {},
                    "msd_cm_between_classes": {}, "mae_cm_per_distance": {}, "msd_cm_per_distance": {},
                    "rows_per_distance": {}}
    present = tuple(float(cm) for cm in np.unique(truth_cm[np.isfinite(truth_cm)]))
    for cm in present:
        result["rows_per_distance"][f"{cm:g}"] = int(np.isclose(truth_cm, cm).sum())
    for group, distances in (("per_class", CLASSES_CM), ("between_classes", BETWEEN_CLASSES_CM),
                             ("per_distance", present)):
        for cm in distances:
            errors = _errors(estimate_cm, truth_cm, cm)
            errors = errors[np.isfinite(errors)]
            if len(errors):
                result[f"mae_cm_{group}"][f"{cm:g}"] = round(float(np.abs(errors).mean()), 2)
                result[f"msd_cm_{group}"][f"{cm:g}"] = round(float(errors.mean()), 2)
    for key in ("mae_cm", "msd_cm"):
        per_class = list(result[f"{key}_per_class"].values())
        between = list(result[f"{key}_between_classes"].values())
        result[key] = round(float(np.mean(per_class)), 2) if per_class else None
        result[f"{key}_between_classes_mean"] = round(float(np.mean(between)), 2) if between else None
    result["rows"] = int(len(truth_cm))
    result["no_estimate"] = int(np.isnan(estimate_cm).sum())
    result["no_distance"] = int((~np.isfinite(truth_cm)).sum())  # rows without a true distance: none expected
    result["off_class_rows"] = int(sum(n for cm, n in result["rows_per_distance"].items()
                                       if not np.isclose(float(cm), CLASSES_CM).any()))
    return result


def format_table(name: str, figures: dict) -> str:
    """Two sections: the paper's classes (and the distances between them) with their means, then
    every distance the data holds, each with its rows."""
    classes = list(figures["mae_cm_per_class"])
    between = list(figures["mae_cm_between_classes"])
    head = " ".join(f"{c:>7}" for c in classes + between)
    lines = [f"{name}", f"  the paper's classes", f"  {'cm':>4} {head}    mean  between"]
    for key in ("mae_cm", "msd_cm"):
        values = [figures[f"{key}_per_class"][c] for c in classes] + [figures[f"{key}_between_classes"][c] for c in between]
        mean, mean_between = figures[key], figures[f"{key}_between_classes_mean"]
        lines.append(f"  {key[:3].upper():>4} " + " ".join(f"{v:7.2f}" for v in values)
                     + (f" {mean:7.2f}" if mean is not None else "       -")
                     + (f"  {mean_between:7.2f}" if mean_between is not None else ""))
    distances = list(figures["rows_per_distance"])
    lines += [f"  every distance in the data ({plural(figures['rows'], 'row')}, "
              f"{figures['off_class_rows']} at no class distance, {figures['no_estimate']} without an estimate)",
              f"  {'cm':>4} " + " ".join(f"{c:>7}" for c in distances),
              f"  {'rows':>4} " + " ".join(f"{figures['rows_per_distance'][c]:7d}" for c in distances)]
    for key in ("mae_cm", "msd_cm"):
        values = [figures[f"{key}_per_distance"].get(c) for c in distances]
        lines.append(f"  {key[:3].upper():>4} " + " ".join("      -" if v is None else f"{v:7.2f}" for v in values))
    return "\n".join(lines)


VIEW_NAMES = ("Front", "Side", "Back/Ambiguous")
VIEW_COLOURS = ((60, 160, 60), (200, 120, 30), (40, 40, 200))  # BGR


def draw_area_distribution(dataset: Dataset, path: Path, size: tuple[int, int] = (900, 560)) -> None:
    """Fig. 6: per class, per view, the W×H quartiles (box) and 5-95% range (whisker), log scale."""
    width, height = size
    image = np.full((height, width, 3), 255, np.uint8)
    left, right, top, bottom = 90, 20, 40, 60
    views = dataset.features[:, VIEW_COLUMNS].argmax(axis=1)
    area = dataset.features[:, HEAD_AREA]
    classes = [c for c in CLASSES_CM if np.isclose(dataset.distance_cm, c).any()]
    if not classes:
        raise DatasetError(f"no rows at the class distances {list(CLASSES_CM)} cm to draw: leave out --plot")
    lo, hi = np.log10(np.nanpercentile(area, 0.5)), np.log10(np.nanpercentile(area, 99.5))
    to_y = lambda a: int(round(height - bottom - (np.log10(a) - lo) / (hi - lo) * (height - top - bottom)))
    slot = (width - left - right) / len(classes)
    font = cv2.FONT_HERSHEY_SIMPLEX
    cv2.putText(image, "head-box area W x H (px^2, 960-wide frame) per class and view", (left, 25), font, 0.55, (0, 0, 0), 1, cv2.LINE_AA)
    for tick in 10 ** np.arange(np.floor(lo), np.ceil(hi) + 0.5, 0.5):
        if 10 ** lo <= tick <= 10 ** hi:
            y = to_y(tick)
            cv2.line(image, (left, y), (width - right, y), (225, 225, 225), 1)
            cv2.putText(image, f"{tick:.0f}", (5, y + 5), font, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
    for i, cm in enumerate(classes):
        x0 = left + i * slot
        cv2.putText(image, f"{cm:g} cm", (int(x0 + slot / 2 - 30), height - bottom + 25), font, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
        for v, colour in enumerate(VIEW_COLOURS):
            values = area[np.isclose(dataset.distance_cm, cm) & (views == v) & np.isfinite(area)]
            if len(values) < 5:
                continue
            p5, p25, p50, p75, p95 = np.percentile(values, [5, 25, 50, 75, 95])
            x = int(x0 + slot * (v + 1) / 4)
            cv2.line(image, (x, to_y(p5)), (x, to_y(p95)), colour, 1)
            cv2.rectangle(image, (x - 10, to_y(p75)), (x + 10, to_y(p25)), colour, 2)
            cv2.line(image, (x - 10, to_y(p50)), (x + 10, to_y(p50)), colour, 2)
    for v, (name, colour) in enumerate(zip(VIEW_NAMES, VIEW_COLOURS)):
        cv2.putText(image, name, (left + 10 + 160 * v, height - 12), font, 0.5, colour, 2, cv2.LINE_AA)
    path.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(path), image):
        raise OSError(f"cannot write {path}")
