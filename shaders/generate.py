#!/usr/bin/env python3
"""Generates the seeded part of closure-lod's material corpus.

    python3 shaders/generate.py [--seed 1] [--textures] [--shared ../shared/corpus]

Writes, relative to this folder:
  generated/<family>_<variant>_<NNNN>.osl   the seeded materials (stale ones are removed)
  extremes/sum_10000_terms.osl, extremes/nested_layers_100.osl, extremes/mix_chain_64.osl
  manifest.txt                              every corpus material, sorted
  generated/textures/*.exr, materials/textures/*.exr   with --textures (needs oiiotool)

The output depends only on --seed (and the shared corpus listing for the manifest):
re-running rewrites the same bytes, and files whose content did not change are not
touched. Python 3 standard library only.
"""

import argparse
import hashlib
import os
import random
import re
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.dont_write_bytecode = True  # keep corpusgen/ free of __pycache__

from corpusgen import data  # noqa: E402
from corpusgen import extremes as ext  # noqa: E402
from corpusgen.fam_classic import emissive, legacy, special, volume  # noqa: E402
from corpusgen.fam_cycles import cycles  # noqa: E402
from corpusgen.fam_dielectric import glass, liquid, plastic  # noqa: E402
from corpusgen.fam_metal import car_paint, metal, schlick  # noqa: E402
from corpusgen.fam_organic import fabric, foliage, hair, legacy_subsurface, subsurface  # noqa: E402
from corpusgen.fam_surface import blend, layered  # noqa: E402

# family -> (builder, variants, count). Variants are used round-robin so that each
# appears count/len(variants) times; everything else is drawn from the family's RNG.
FAMILIES = [
    ("metal", metal, sorted(data.METALS), 70),
    ("car_paint", car_paint, sorted(data.PAINT_COLOURS), 36),
    ("schlick", schlick, ["metal", "iridescent", "pearl", "tinted_glass", "coated_plastic"], 25),
    ("plastic", plastic, sorted(data.PLASTIC_COLOURS), 50),
    ("glass", glass, ["clear", "frosted", "bottle_green", "amber", "cobalt", "smoke", "rose", "ice",
                      "hammered", "etched", "coated"], 44),
    ("liquid", liquid, sorted(data.LIQUIDS), 36),
    ("fabric", fabric, sorted(data.FABRIC_COLOURS), 50),
    ("subsurface", subsurface, sorted(data.SUBSURFACE), 42),
    ("sss_legacy", legacy_subsurface, ["skin_light", "marble", "wax", "milk", "jade", "soap"], 6),
    ("hair", hair, sorted(data.HAIR), 16),
    ("cutout", foliage, ["leaf", "grass_card", "autumn_leaf", "fern", "paper_lantern", "lace",
                         "chain_fence", "perforated_sheet"], 32),
    ("layered", layered, ["ceramic_tile", "wood_varnish", "painted_metal", "leather", "stone",
                          "wet_asphalt", "brick", "decal"], 56),
    ("blend", blend, ["moss_on_stone", "rust_on_steel", "snow_on_rock", "dust_on_glass",
                      "gold_leaf_on_wood", "wet_dry_soil", "frost_on_metal", "paint_drips"], 32),
    ("emissive", emissive, ["blackbody_lamp", "lava", "screen", "neon", "led_panel", "glow_sign",
                            "lightbulb"], 35),
    ("legacy", legacy, ["matte", "rough_matte", "plastic_phong", "ward_brushed", "microfacet_glossy",
                        "microfacet_glass", "mirror", "glass", "paper", "uber", "screen_door"], 55),
    ("volume", volume, ["fog", "smoke", "cloud", "ink_cloud", "murky_water", "boundary"], 18),
    ("special", special, ["environment", "env_texture", "shadow_catcher", "matte_object", "aov_debug",
                          "transparent_bsdf", "label_aov"], 14),
    ("cycles", cycles, ["toon_cel", "toon_outline", "ramp_diffuse", "ramp_phong", "velvet", "sheen_cloth",
                        "ao_dirt", "f82_metal", "multiscatter_glass", "multiscatter_aniso_metal",
                        "thin_glass_window", "thin_subsurface_leaf", "bssrdf_skin", "hair_classic",
                        "hair_chiang_cycles", "hair_huang", "volume_hg", "volume_fournier", "volume_mie",
                        "volume_rayleigh", "volume_absorption", "portal"], 30),
]

# oiiotool recipes for the small textures the materials read (64x64, half, zip).
# DateTime is pinned and the command line is not recorded so the bytes are stable.
TEXTURE_RECIPES = {
    "checker": ["--pattern", "checker:width=8:height=8:color1=0.05,0.05,0.05:color2=0.9,0.9,0.9", "64x64", "3"],
    "noise_grey": ["--pattern", "noise:type=uniform:min=0:max=1:mono=1:seed=11", "64x64", "3", "--blur", "5x5",
                   "--subc", "0.5", "--mulc", "3", "--addc", "0.5", "--clamp:min=0:max=1"],
    "noise_colour": ["--pattern", "noise:type=uniform:min=0:max=1:seed=12", "64x64", "3", "--blur", "5x5",
                     "--subc", "0.5", "--mulc", "3", "--addc", "0.5", "--clamp:min=0:max=1"],
    "gradient": ["--pattern", "fill:left=0.02,0.02,0.05:right=0.95,0.8,0.5", "64x64", "3"],
    "scratches": ["--pattern", "noise:type=uniform:min=0:max=1:mono=1:seed=13", "64x64", "3", "--blur", "1x25",
                  "--subc", "0.5", "--mulc", "6", "--addc", "0.5", "--clamp:min=0:max=1"],
    "normal_bumps": ["--pattern", "noise:type=uniform:min=0:max=1:seed=14", "64x64", "3", "--blur", "7x7",
                     "--subc", "0.5", "--mulc", "1.2,1.2,0", "--addc", "0.5,0.5,1", "--clamp:min=0:max=1"],
    "mask_stripes": ["--pattern", "checker:width=64:height=8:color1=0,0,0:color2=1,1,1", "64x64", "3"],
}
TEXTURE_DIRS = ["generated/textures", "materials/textures"]

# Shaders of the shared corpus left out of the manifest, with the reason.
SHARED_EXCLUDED = {
    "appleseed/shaders/as_metal.osl": "includes appleseed/math/as_math_helpers.h, which is not in the corpus",
}


def write_if_changed(path, text):
    """Atomic write (temp file + rename) that leaves an unchanged file untouched."""
    data_bytes = text.encode("utf-8")
    if os.path.exists(path):
        with open(path, "rb") as f:
            if f.read() == data_bytes:
                return False
    os.makedirs(os.path.dirname(path), exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=os.path.dirname(path), prefix=".tmp_")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data_bytes)
        os.chmod(tmp, 0o644)  # mkstemp creates 0600; these are ordinary source files
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return True


def generate_materials(seed):
    """Returns {relative path: text} for every generated material, in order."""
    out = {}
    seen = set()
    index = 0
    for family, build, variants, count in FAMILIES:
        # One RNG per family, so that changing one family leaves the others' bytes alone.
        rng = random.Random("closure-lod:%d:%s" % (seed, family))
        for i in range(count):
            index += 1
            variant = variants[i % len(variants)]
            name = "%s_%s_%04d" % (family, variant, index)
            # A variant with few random choices can repeat an earlier material: draw
            # again (the RNG has moved on, so this stays deterministic).
            for _attempt in range(50):
                sh = build(rng, name, variant)
                digest = hashlib.sha1(sh.render().replace(name, "NAME").encode()).hexdigest()
                if digest not in seen:
                    break
            seen.add(digest)
            sh.header.append("Generated by shaders/generate.py --seed %d (family %s, variant %s)." % (seed, family, variant))
            sh.header.append("Do not edit: change the generator and re-run it.")
            out["generated/%s.osl" % name] = sh.render()
    return out


def shared_closure_shaders(shared):
    """Shared-corpus shaders that emit a closure (tier >= 1 in its FILES.md)."""
    files_md = os.path.join(shared, "FILES.md")
    if not os.path.exists(files_md):
        sys.exit("generate.py: error: %s not found (pass --shared DIR)" % files_md)
    paths = []
    row = re.compile(r"^\| `([^`]+\.osl)` \| (\d+) \|")
    with open(files_md, encoding="utf-8") as f:
        for line in f:
            m = row.match(line)
            if m and int(m.group(2)) >= 1 and m.group(1) not in SHARED_EXCLUDED:
                if not os.path.exists(os.path.join(shared, m.group(1))):
                    sys.exit("generate.py: error: FILES.md lists %s, which does not exist" % m.group(1))
                paths.append(m.group(1))
    return paths


def make_textures():
    for d in TEXTURE_DIRS:
        os.makedirs(os.path.join(HERE, d), exist_ok=True)
        for name in sorted(TEXTURE_RECIPES):
            out = os.path.join(HERE, d, name + ".exr")
            cmd = (["oiiotool", "--nosoftwareattrib"] + TEXTURE_RECIPES[name]
                   + ["-d", "half", "--sattrib", "DateTime", "2026:01:01 00:00:00", "--compression", "zip", "-o", out])
            subprocess.run(cmd, check=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[1])
    ap.add_argument("--seed", type=int, default=1, help="RNG seed (default 1, the committed corpus)")
    ap.add_argument("--textures", action="store_true", help="also (re)create the EXR textures with oiiotool")
    ap.add_argument("--shared", default=os.path.join(HERE, "..", "..", "shared", "corpus"),
                    help="the shared corpus, for the manifest (default ../../shared/corpus)")
    ap.add_argument("--check", action="store_true", help="only report whether any file would change (exit 1 if so)")
    args = ap.parse_args()

    files = generate_materials(args.seed)
    files.update(ext.generated_extremes())

    # Duplicated texts would make the corpus smaller than it looks.
    digests = {}
    for path, text in files.items():
        body = text.replace(os.path.basename(path)[:-4], "NAME")
        digests.setdefault(hashlib.sha1(body.encode()).hexdigest(), []).append(path)
    dups = [v for v in digests.values() if len(v) > 1]

    gen_dir = os.path.join(HERE, "generated")
    wanted = {os.path.basename(p) for p in files if p.startswith("generated/")}
    stale = sorted(f for f in os.listdir(gen_dir) if f.endswith(".osl") and f not in wanted) if os.path.isdir(gen_dir) else []

    changed = 0
    if args.check:
        for path, text in files.items():
            full = os.path.join(HERE, path)
            if not os.path.exists(full) or open(full, encoding="utf-8").read() != text:
                changed += 1
    else:
        for path, text in files.items():
            changed += write_if_changed(os.path.join(HERE, path), text)
        for f in stale:
            os.unlink(os.path.join(gen_dir, f))
        if args.textures:
            make_textures()

    # The manifest lists what is on disk after this run, plus the shared corpus.
    local = []
    for d in ("generated", "materials", "extremes", "examples"):
        full = os.path.join(HERE, d)
        if os.path.isdir(full):
            local += ["%s/%s" % (d, f) for f in os.listdir(full) if f.endswith(".osl")]
    if args.check:
        local = sorted(set(local) - {"generated/" + f for f in stale} | set(files))
    shared = ["../../shared/corpus/" + p for p in shared_closure_shaders(args.shared)]
    manifest = "".join(p + "\n" for p in sorted(set(local) | set(shared)))
    mpath = os.path.join(HERE, "manifest.txt")
    if args.check:
        changed += (not os.path.exists(mpath)) or open(mpath, encoding="utf-8").read() != manifest
    else:
        changed += write_if_changed(mpath, manifest)

    counts = {}
    for family, _, _, count in FAMILIES:
        counts[family] = count
    print("generated %d materials in %d families (%s), %d generated extremes; %d shared corpus shaders; "
          "manifest %d entries; %d files %s, %d stale removed"
          % (sum(counts.values()), len(counts), ", ".join("%s %d" % kv for kv in counts.items()),
             len(files) - sum(counts.values()), len(shared), manifest.count("\n"), changed,
             "would change" if args.check else "written", 0 if args.check else len(stale)))
    for group in dups:
        print("warning: identical materials (up to their name): %s" % ", ".join(group), file=sys.stderr)
    return 1 if (args.check and (changed or stale)) else 0


if __name__ == "__main__":
    sys.exit(main())
