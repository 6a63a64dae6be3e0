#!/usr/bin/env python3
"""Writes docs/stages.md from `graspflow stages --markdown` and the hand-written parts below.

Usage: tools/stage-docs.py [BUILD_DIR]   (default: build)
"""
import re
import subprocess
import sys
from pathlib import Path

root = Path(__file__).resolve().parent.parent
build = Path(sys.argv[1]) if len(sys.argv) > 1 else root / "build"
md = subprocess.run([str(build / "graspflow"), "stages", "--markdown"], check=True, capture_output=True, text=True).stdout
sections = {}
for part in re.split(r"(?=^### `)", md, flags=re.M):
    m = re.match(r"### `([^`]+)`", part)
    if m:
        sections[m.group(1)] = part.strip() + "\n"

template = (root / "docs" / "stages.template.md").read_text()
pictures = {
    "segment.chroma_key": ("stages/segment_mask.png", "the mask (frame 8 of graphs/towel_corners.yaml)"),
    "flow.dis": ("stages/flow_confidence.png", "the round-trip confidence C(u) on the foreground box (bright: 1)"),
    "border.score": ("stages/border_border.png", "the score S_t as a heat map, border points B_t dotted"),
    "corners.ransac": ("stages/corners_corners.png", "the corners drawn over the image: sides in red, tips circled"),
    "stereo.sgbm": ("stages/stereo_disparity.png", "the disparity, matched only around the corners' tips"),
    "localize.plane": ("stages/localize_localized.png", "accepted corners circled in yellow, with their normal"),
    "grasp.corner": ("stages/grasp_grasps.png", "the grasps 5 cm in from each tip: closing axis and rank"),
}

def family(match):
    prefix = match.group(1)
    out = ""
    for name in sorted(k for k in sections if k.startswith(prefix)):
        out += sections[name]
        if name in pictures:
            out += "\n![%s](img/%s)\n\n*%s*\n" % (name, pictures[name][0], pictures[name][1])
        out += "\n"
    used.update(k for k in sections if k.startswith(prefix))
    return out

used = set()
text = re.sub(r"<!-- family: ([a-z_]+\.) -->\n", family, template)
missing = sorted(set(sections) - used)
if missing:
    sys.exit("stage types without a family in docs/stages.template.md: " + ", ".join(missing))
(root / "docs" / "stages.md").write_text(text)
