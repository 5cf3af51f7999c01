"""Physical constants the generated materials draw from.

Complex indices of refraction (n, k) are sampled at roughly 650, 550 and 450 nm
(the R, G, B of a linear sRGB renderer), rounded from the usual measured tables
(Palik; Rakic 1998; Johnson & Christy 1972, as tabulated by refractiveindex.info
and shipped with pbrt/Mitsuba). They are good to a few percent, which is what a
look-development shader needs.
"""

# name -> (n rgb, k rgb)
METALS = {
    "gold": ((0.143, 0.374, 1.442), (3.983, 2.386, 1.603)),
    "silver": ((0.155, 0.117, 0.138), (4.828, 3.122, 2.147)),
    "copper": ((0.200, 0.924, 1.102), (3.912, 2.452, 2.142)),
    "aluminium": ((1.657, 0.880, 0.521), (9.224, 6.270, 4.837)),
    "iron": ((2.912, 2.950, 2.585), (3.089, 2.932, 2.767)),
    "chrome": ((3.180, 3.180, 2.300), (3.330, 3.330, 3.140)),
    "titanium": ((2.160, 1.930, 1.730), (2.930, 2.610, 2.370)),
    "nickel": ((1.990, 1.830, 1.640), (3.750, 3.330, 2.830)),
    "platinum": ((2.375, 2.085, 1.845), (4.265, 3.715, 3.137)),
    "brass": ((0.444, 0.527, 1.094), (3.695, 2.765, 1.829)),
    "tungsten": ((4.370, 3.300, 3.060), (3.300, 2.800, 2.600)),
    "cobalt": ((2.190, 2.030, 1.730), (4.040, 3.740, 3.350)),
    "zinc": ((1.550, 0.930, 0.620), (5.000, 4.300, 3.600)),
    "lead": ((1.910, 1.830, 1.440), (3.510, 3.400, 3.180)),
}

# Approximate normal-incidence reflectance of the same metals, for the
# Schlick-style closures (f0) that take a colour instead of (n, k).
METAL_F0 = {
    "gold": (1.000, 0.766, 0.336),
    "silver": (0.972, 0.960, 0.915),
    "copper": (0.955, 0.638, 0.538),
    "aluminium": (0.913, 0.922, 0.924),
    "iron": (0.562, 0.565, 0.578),
    "chrome": (0.549, 0.556, 0.554),
    "titanium": (0.542, 0.497, 0.449),
    "nickel": (0.660, 0.609, 0.526),
    "platinum": (0.673, 0.637, 0.585),
    "brass": (0.910, 0.778, 0.423),
    "tungsten": (0.504, 0.498, 0.478),
    "cobalt": (0.662, 0.655, 0.634),
    "zinc": (0.664, 0.824, 0.850),
    "lead": (0.632, 0.626, 0.641),
}

# Dielectrics: name -> IOR at ~550 nm.
IOR = {
    "water": 1.333,
    "ice": 1.309,
    "ethanol": 1.361,
    "milk": 1.350,
    "olive_oil": 1.470,
    "honey": 1.490,
    "syrup": 1.470,
    "wine": 1.344,
    "juice": 1.346,
    "coffee": 1.340,
    "acrylic": 1.490,
    "polycarbonate": 1.585,
    "polypropylene": 1.490,
    "pvc": 1.540,
    "abs": 1.530,
    "crown_glass": 1.520,
    "flint_glass": 1.620,
    "borosilicate": 1.474,
    "quartz": 1.544,
    "sapphire": 1.770,
    "diamond": 2.417,
    "amber": 1.550,
    "lacquer": 1.500,
    "clearcoat": 1.500,
    "skin": 1.400,
    "wax": 1.440,
    "marble": 1.486,
    "jade": 1.660,
    "pearl": 1.530,
    "varnish": 1.520,
    "ceramic_glaze": 1.520,
}

# Base colours in linear sRGB.
PAINT_COLOURS = {
    "red": (0.55, 0.02, 0.02),
    "racing_green": (0.01, 0.12, 0.04),
    "midnight_blue": (0.01, 0.03, 0.15),
    "silver": (0.55, 0.56, 0.58),
    "black": (0.01, 0.01, 0.012),
    "white": (0.80, 0.80, 0.78),
    "orange": (0.80, 0.22, 0.01),
    "yellow": (0.85, 0.60, 0.02),
    "purple": (0.15, 0.02, 0.25),
    "teal": (0.01, 0.30, 0.28),
    "bronze": (0.30, 0.16, 0.06),
    "candy_apple": (0.45, 0.00, 0.01),
}

PLASTIC_COLOURS = {
    "red": (0.60, 0.04, 0.03),
    "blue": (0.03, 0.12, 0.55),
    "yellow": (0.75, 0.55, 0.02),
    "green": (0.05, 0.40, 0.06),
    "white": (0.82, 0.82, 0.80),
    "black": (0.02, 0.02, 0.02),
    "grey": (0.25, 0.25, 0.26),
    "orange": (0.80, 0.25, 0.02),
    "pink": (0.80, 0.30, 0.40),
    "cyan": (0.05, 0.50, 0.60),
}

FABRIC_COLOURS = {
    "crimson": (0.35, 0.01, 0.03),
    "navy": (0.01, 0.02, 0.10),
    "indigo": (0.05, 0.09, 0.20),
    "olive": (0.15, 0.16, 0.04),
    "cream": (0.70, 0.62, 0.45),
    "charcoal": (0.05, 0.05, 0.05),
    "mustard": (0.50, 0.32, 0.02),
    "emerald": (0.01, 0.25, 0.08),
    "plum": (0.18, 0.03, 0.14),
    "sand": (0.55, 0.45, 0.30),
}

# Subsurface: name -> (albedo, mean free path per channel in scene units (cm), ior).
SUBSURFACE = {
    "skin_light": ((0.85, 0.62, 0.52), (1.00, 0.38, 0.20), 1.40),
    "skin_medium": ((0.65, 0.42, 0.30), (0.90, 0.33, 0.17), 1.40),
    "skin_dark": ((0.36, 0.22, 0.15), (0.80, 0.30, 0.15), 1.40),
    "wax": ((0.90, 0.82, 0.60), (0.60, 0.50, 0.30), 1.44),
    "marble": ((0.88, 0.87, 0.85), (0.80, 0.75, 0.70), 1.49),
    "jade": ((0.30, 0.65, 0.35), (0.30, 0.80, 0.40), 1.66),
    "milk": ((0.95, 0.93, 0.88), (1.10, 1.00, 0.80), 1.35),
    "soap": ((0.85, 0.90, 0.80), (0.90, 1.00, 0.80), 1.45),
    "apple": ((0.80, 0.72, 0.45), (0.50, 0.40, 0.20), 1.38),
    "potato": ((0.77, 0.62, 0.21), (0.40, 0.30, 0.10), 1.38),
    "ketchup": ((0.60, 0.05, 0.02), (0.30, 0.05, 0.02), 1.38),
    "cheese": ((0.90, 0.70, 0.30), (0.50, 0.40, 0.20), 1.40),
    "chocolate": ((0.30, 0.15, 0.08), (0.10, 0.05, 0.03), 1.45),
    "rubber_soft": ((0.20, 0.20, 0.20), (0.10, 0.10, 0.10), 1.52),
}

# Liquids: name -> (ior, transmission colour at depth, depth, scattering albedo, anisotropy)
LIQUIDS = {
    "water": (1.333, (0.92, 0.97, 0.99), 1.0, (0.0, 0.0, 0.0), 0.0),
    "sea_water": (1.339, (0.35, 0.75, 0.70), 0.5, (0.30, 0.60, 0.55), 0.6),
    "honey": (1.490, (0.85, 0.48, 0.05), 0.15, (0.10, 0.06, 0.01), 0.0),
    "red_wine": (1.344, (0.45, 0.02, 0.06), 0.10, (0.0, 0.0, 0.0), 0.0),
    "white_wine": (1.344, (0.95, 0.90, 0.55), 0.30, (0.0, 0.0, 0.0), 0.0),
    "olive_oil": (1.470, (0.80, 0.75, 0.15), 0.20, (0.05, 0.05, 0.01), 0.0),
    "coffee": (1.340, (0.25, 0.10, 0.03), 0.02, (0.05, 0.02, 0.01), 0.3),
    "orange_juice": (1.346, (0.95, 0.45, 0.02), 0.05, (0.80, 0.40, 0.02), 0.5),
    "milk": (1.350, (0.95, 0.93, 0.88), 0.01, (0.98, 0.97, 0.93), 0.8),
    "cola": (1.350, (0.30, 0.08, 0.02), 0.05, (0.0, 0.0, 0.0), 0.0),
    "maple_syrup": (1.470, (0.70, 0.30, 0.05), 0.10, (0.02, 0.01, 0.0), 0.0),
    "ink": (1.340, (0.02, 0.02, 0.08), 0.01, (0.01, 0.01, 0.02), 0.0),
}

# Hair: name -> (eumelanin, pheomelanin) concentrations for the d'Eon/Chiang model.
HAIR = {
    "blonde": (0.30, 0.25),
    "light_brown": (0.60, 0.20),
    "brunette": (1.30, 0.25),
    "black": (8.00, 0.10),
    "auburn": (0.80, 0.90),
    "red": (0.40, 1.40),
    "grey": (0.05, 0.02),
    "platinum": (0.02, 0.01),
}

TEXTURES = {
    # name -> what it holds (see generate.py's texture recipes)
    "checker": "8-texel black/white checker",
    "grid": "thin grid lines, white on black (tiles, grout)",
    "noise_grey": "smoothed value noise, grey",
    "noise_colour": "smoothed value noise, three independent channels",
    "normal_bumps": "tangent-space normal map, mostly (0.5, 0.5, 1)",
    "scratches": "streaky roughness variation",
    "mask_stripes": "0/1 stripes, an opacity mask",
    "gradient": "left-to-right ramp",
}
