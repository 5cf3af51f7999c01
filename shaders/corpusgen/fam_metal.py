"""Metals (conductor_bsdf with measured complex IORs) and car paints."""

from . import patterns as pt
from .data import METALS, METAL_F0, PAINT_COLOURS, IOR
from .osl import Shader, col, fnum


def metal(rng, name, variant):
    n, k = METALS[variant]
    finish = rng.choice(["polished", "satin", "brushed", "hammered", "worn", "lacquered", "anodised", "tarnished"])
    if variant not in ("titanium", "aluminium", "iron", "chrome", "nickel") and finish == "anodised":
        finish = "satin"
    sh = Shader(name, "surface", "%s %s metal" % (finish.capitalize(), variant), rng)
    sh.header.append("%s %s: conductor_bsdf with the measured complex IOR of %s." % (finish.capitalize(), variant, variant))

    base_rough = {"polished": 0.05, "satin": 0.3, "brushed": 0.35, "hammered": 0.2, "worn": 0.4,
                  "lacquered": 0.25, "anodised": 0.2, "tarnished": 0.45}[finish]
    base_rough = round(min(1.0, max(0.0, base_rough + rng.uniform(-0.05, 0.1))), 3)
    eta = sh.param("color", "ior", col(n), "Real part of the complex IOR (R, G, B)")
    ext = sh.param("color", "extinction", col(k), "Imaginary part of the complex IOR")
    tint = None
    if rng.random() < 0.3:
        tint = sh.cparam("tint", (1.0, 1.0, 1.0), "Artistic tint (1 = physical)")

    if finish == "hammered":
        Nn = pt.perturbed_normal(sh, rng, kinds=("cells", "noise"))
    elif finish in ("worn", "tarnished"):
        Nn = pt.perturbed_normal(sh, rng, kinds=("none", "noise", "map", "bumpfn"))
    else:
        Nn = pt.perturbed_normal(sh, rng, kinds=("none", "none", "noise", "map"))
    rough = pt.roughness(sh, rng, base_rough, allow_texture=finish in ("worn", "brushed", "satin"))

    aniso = None
    if finish == "brushed":
        aniso = sh.fparam("anisotropy", round(rng.uniform(0.5, 0.9), 2), "Brushing anisotropy", 0.0, 1.0)
    elif rng.random() < 0.2:
        aniso = sh.fparam("anisotropy", round(rng.uniform(0.0, 0.4), 2), "Anisotropy", 0.0, 1.0)
    U = pt.tangent(sh, rng, Nn)
    sh.line("float alpha = %s;" % pt.alpha_of(sh, rng, rough))
    if aniso:
        sh.line("float alpha_x = alpha * (1.0 - %s);" % aniso)
        sh.line("float alpha_y = alpha;")
    else:
        sh.line("float alpha_x = alpha;")
        sh.line("float alpha_y = alpha;")
    dist = '"ggx"' if rng.random() < 0.9 else '"beckmann"'

    film = ""
    if finish == "anodised":
        thick = sh.fparam("oxide_thickness", rng.choice([250.0, 320.0, 400.0, 480.0, 550.0]), "Oxide layer thickness in nm", 0.0, 2000.0)
        film = ', "thinfilm_thickness", %s, "thinfilm_ior", %s' % (thick, fnum(rng.choice([1.8, 2.2, 2.4])))
    elif finish == "polished" and rng.random() < 0.25:
        heat = sh.iparam("heat_tint", 1, "Thin oxide from heating", widget="checkBox")
        sh.line("float film = %s ? %s : 0.0;" % (heat, fnum(rng.choice([80.0, 150.0, 300.0]))))
        film = ', "thinfilm_thickness", film, "thinfilm_ior", 1.9'
    lobe = "conductor_bsdf(%s, %s, alpha_x, alpha_y, %s, %s, %s%s)" % (Nn, U, eta, ext, dist, film)
    if tint:
        lobe = "%s * %s" % (tint, lobe)
    sh.line("closure color metal = %s;" % lobe)
    result = "metal"

    if finish == "lacquered":
        cr = sh.fparam("lacquer_roughness", round(rng.uniform(0.0, 0.15), 3), "Lacquer roughness", 0.0, 1.0)
        ct = sh.cparam("lacquer_tint", rng.choice([(1.0, 1.0, 1.0), (1.0, 0.9, 0.6), (0.9, 0.95, 1.0)]), "Lacquer colour")
        sh.line("float ca = %s * %s;" % (cr, cr))
        sh.line('closure color lacquer = %s * dielectric_bsdf(N, %s, color(1.0), color(0.0), ca, ca, %s, "ggx");'
                % (ct, U, fnum(IOR["lacquer"])))
        result = "layer(lacquer, metal)"
    elif finish in ("tarnished", "worn"):
        patina = {"copper": (0.12, 0.45, 0.35), "brass": (0.20, 0.30, 0.15), "iron": (0.30, 0.10, 0.03),
                  "silver": (0.08, 0.07, 0.06)}.get(variant, (0.25, 0.24, 0.22))
        pc = sh.cparam("patina_color", patina, "Colour of the corrosion layer")
        cov = sh.fparam("patina_coverage", round(rng.uniform(0.2, 0.6), 2), "How much of the surface is corroded", 0.0, 1.0)
        sh.line("float corrosion = smoothstep(1.0 - %s - 0.1, 1.0 - %s + 0.1, 0.5 + %s);"
                % (cov, cov, pt.fbm_call(sh, rng, "P * 4.0")))
        if rng.random() < 0.5:
            sh.line("closure color patina = oren_nayar_diffuse_bsdf(%s, %s, 0.8);" % (Nn, pc))
        else:
            sh.line("closure color patina = %s * diffuse(%s);" % (pc, Nn))
        result = "mix(metal, patina, corrosion)"
    if rng.random() < 0.15:
        result = pt.cutout(sh, rng, "(%s)" % result if "+" in result else result, source="stripes")
    sh.result(result)
    return sh


def car_paint(rng, name, variant):
    base = PAINT_COLOURS[variant]
    style = rng.choice(["metallic", "metallic", "pearlescent", "solid", "matte", "candy"])
    if variant == "candy_apple":
        style = "candy"
    sh = Shader(name, "surface", "%s %s car paint" % (variant.replace("_", " ").capitalize(), style), rng)
    sh.header.append("%s car paint, %s: clearcoat over a flake layer over a base coat." % (variant.replace("_", " "), style))
    if rng.random() < 0.25:
        sh.output("paint")

    bc = pt.albedo(sh, rng, base, "base_color", allow_texture=False, label="Base coat colour")
    if rng.random() < 0.5:
        ec = sh.cparam("flop_color", tuple(c * 0.35 for c in base), "Colour at grazing angles (flop)")
        # Face colour head-on, flop colour towards grazing angles.
        sh.line("float facing = max(dot(-I, N), 0.0);")
        sh.line("color base_tint = mix(%s, %s, pow(facing, %s));" % (ec, bc, fnum(rng.choice([0.5, 1.0, 2.0]))))
        bc = "base_tint"
    br = fnum(round(rng.uniform(0.3, 0.8), 2))
    if rng.random() < 0.5:
        sh.line("closure color base = oren_nayar_diffuse_bsdf(N, %s, %s);" % (bc, br))
    else:
        sh.line("closure color base = burley_diffuse_bsdf(N, %s, %s);" % (bc, br))
    sh.line("vector U = normalize(dPdu);")

    under = "base"
    if style in ("metallic", "pearlescent", "candy"):
        fs = sh.fparam("flake_scale", rng.choice([400.0, 800.0, 1500.0, 3000.0]), "Flakes per scene unit", 1.0, 10000.0)
        fd = sh.fparam("flake_density", round(rng.uniform(0.3, 0.8), 2), "Fraction of cells with a flake", 0.0, 1.0)
        fo = sh.fparam("flake_orientation", round(rng.uniform(0.1, 0.5), 2), "Random tilt of the flakes", 0.0, 1.0)
        fr = sh.fparam("flake_roughness", round(rng.uniform(0.1, 0.35), 2), "Flake roughness", 0.0, 1.0)
        sh.line("vector cell = cellnoise(P * %s);" % fs)
        sh.line("float flake = step(1.0 - %s, cell[0]);" % fd)
        sh.line("normal Nf = normalize(N + %s * (cell - vector(0.5)));" % fo)
        sh.line("float fa = %s * %s;" % (fr, fr))
        if style == "pearlescent":
            f0 = sh.cparam("pearl_f0", rng.choice([(0.9, 0.8, 1.0), (0.8, 1.0, 0.9), (1.0, 0.85, 0.7)]), "Pearl reflectance at normal incidence")
            f90 = sh.cparam("pearl_f90", (0.3, 0.5, 1.0), "Pearl reflectance at grazing incidence")
            sh.line('closure color flakes = generalized_schlick_bsdf(Nf, U, color(1.0), color(0.0), fa, fa, %s, %s, 5.0, "ggx");' % (f0, f90))
            under = "layer(flake * flakes, base)"
        else:
            metal = rng.choice(["aluminium", "silver", "chrome", "nickel"])
            n, k = METALS[metal]
            fc = sh.cparam("flake_color", tuple(min(1.0, c * 1.6 + 0.1) for c in base), "Flake tint")
            sh.line('closure color flakes = %s * conductor_bsdf(Nf, U, fa, fa, %s, %s, "ggx");' % (fc, col(n), col(k)))
            under = "mix(base, flakes, flake * %s)" % fnum(round(rng.uniform(0.4, 0.9), 2))

    cw = sh.fparam("coat_weight", 1.0, "Clearcoat weight", 0.0, 1.0)
    cr = sh.fparam("coat_roughness", round(rng.uniform(0.0, 0.08), 3) if style != "matte" else 0.4, "Clearcoat roughness", 0.0, 1.0)
    ci = sh.fparam("coat_ior", IOR["clearcoat"], "Clearcoat IOR", 1.0, 3.0)
    if rng.random() < 0.4:
        peel = sh.fparam("orange_peel", round(rng.uniform(0.005, 0.03), 3), "Orange-peel strength of the coat", 0.0, 0.2)
        sh.line("vector peel = snoise(P * %s);" % fnum(rng.choice([60.0, 120.0])))
        sh.line("normal Nc = normalize(N + %s * peel);" % peel)
        Nc = "Nc"
    else:
        Nc = "N"
    sh.line("float ca = %s * %s;" % (cr, cr))
    coat_tint = "color(1.0)"
    if style == "candy":
        coat_tint = sh.cparam("coat_color", tuple(min(1.0, 0.3 + c) for c in base), "Tinted lacquer colour")
    sh.line('closure color coat = %s * %s * dielectric_bsdf(%s, U, color(1.0), color(0.0), ca, ca, %s, "ggx");' % (cw, coat_tint, Nc, ci))
    sh.result("layer(coat, %s)" % under)
    return sh


def schlick(rng, name, variant):
    """Generalised-Schlick materials: iridescence, pearls, coated and tinted glass."""
    sh = Shader(name, "surface", "%s (generalized Schlick)" % variant.replace("_", " "), rng)
    sh.header.append("%s: generalized_schlick_bsdf with artist-friendly f0/f90." % variant.replace("_", " "))
    Nn = pt.perturbed_normal(sh, rng, kinds=("none", "noise", "map"))
    U = pt.tangent(sh, rng, Nn)
    rough = pt.roughness(sh, rng, round(rng.uniform(0.02, 0.4), 3), allow_texture=False)
    sh.line("float a = %s;" % pt.alpha_of(sh, rng, rough))
    if variant == "metal":
        metal = rng.choice(sorted(METAL_F0))
        f0 = sh.cparam("f0", METAL_F0[metal], "Reflectance at normal incidence (%s)" % metal)
        f90 = sh.cparam("f90", (1.0, 1.0, 1.0), "Reflectance at grazing incidence")
        sh.result('generalized_schlick_bsdf(%s, %s, color(1.0), color(0.0), a, a, %s, %s, 5.0, "ggx")' % (Nn, U, f0, f90))
    elif variant == "iridescent":
        f0 = sh.cparam("f0", (0.04, 0.04, 0.04), "Reflectance at normal incidence")
        th = sh.fparam("film_thickness", rng.choice([300.0, 450.0, 600.0, 800.0]), "Thin-film thickness in nm", 0.0, 2000.0)
        fi = sh.fparam("film_ior", round(rng.uniform(1.3, 1.8), 2), "Thin-film IOR", 1.0, 3.0)
        base = sh.cparam("base_color", rng.choice([(0.02, 0.05, 0.02), (0.01, 0.01, 0.03), (0.05, 0.02, 0.0)]), "Shell colour under the film")
        sh.line('closure color film = generalized_schlick_bsdf(%s, %s, color(1.0), color(0.0), a, a, %s, color(1.0), 5.0, "ggx", "thinfilm_thickness", %s, "thinfilm_ior", %s);'
                % (Nn, U, f0, th, fi))
        sh.result("layer(film, %s * diffuse(%s))" % (base, Nn))
    elif variant == "pearl":
        f0 = sh.cparam("f0", (0.06, 0.06, 0.07), "Nacre reflectance at normal incidence")
        f90 = sh.cparam("f90", (0.9, 0.85, 1.0), "Nacre reflectance at grazing incidence")
        alb = sh.cparam("nacre_color", (0.85, 0.82, 0.78), "Body colour")
        sh.line('closure color nacre = generalized_schlick_bsdf(%s, %s, color(1.0), color(0.0), a, a, %s, %s, %s, "ggx");'
                % (Nn, U, f0, f90, fnum(rng.choice([3.0, 5.0]))))
        sh.result("layer(nacre, subsurface_bssrdf(%s, %s, color(0.3, 0.3, 0.35), 0.0))" % (Nn, alb))
    elif variant == "tinted_glass":
        tint = sh.cparam("transmission_color", rng.choice([(0.3, 0.7, 0.4), (0.8, 0.5, 0.2), (0.3, 0.4, 0.8)]), "Transmission tint")
        f0 = sh.cparam("f0", (0.04, 0.04, 0.04), "Reflectance at normal incidence")
        sh.result('generalized_schlick_bsdf(%s, %s, color(1.0), %s, a, a, %s, color(1.0), 5.0, "ggx") + medium_vdf(color(0.0), 1.0, %s, 0.0, 1.5, 0)'
                  % (Nn, U, tint, f0, tint))
    else:  # coated plastic
        base = sh.cparam("base_color", rng.choice([(0.6, 0.05, 0.05), (0.05, 0.2, 0.6), (0.7, 0.7, 0.7)]), "Body colour")
        f0 = sh.fparam("specular", 0.04, "Coat reflectance at normal incidence", 0.0, 0.2)
        sh.line('closure color coat = generalized_schlick_bsdf(%s, %s, color(1.0), color(0.0), a, a, color(%s), color(1.0), 5.0, "ggx");' % (Nn, U, f0))
        sh.result("layer(coat, oren_nayar_diffuse_bsdf(%s, %s, 0.5))" % (Nn, base))
    return sh
