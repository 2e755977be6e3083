# The four materials of the seed paper's Table 1 (Mykhailyshyn et al., "Dexterous Manipulation
# of Deformable Objects via Pneumatic Gripping: Lifting by One End"), strips 50 x 500 mm.
# Units are in the field names and are those Table 1 prints: the areal mass row, printed as
# "m*10^-4 [g/cm^2]", reads as g/cm^2 (0.014 g/cm^2 = 140 g/m^2, a typical thin denim; the
# author's public page confirms it). See models/materials/README.md for every source.
materials:
  1:
    name: thin denim cotton
    f_gripper: 0.50            # friction with the gripper's grid (Table 1)
    areal_mass_g_per_cm2: 0.014
    thickness_mm: 0.28
    k_covering: 1.54           # friction with the neoprene covering (Table 1)
    length_m: 0.500
    width_m: 0.050
    porous: true               # Table 1 / Sec. II-B: "porous easily deformable light"
    bending_rigidity_Nm: 1.0e-5  # ESTIMATE, per unit width (see README)
  2:
    name: 600-denier Cordura outdoor canvas
    f_gripper: 0.57
    areal_mass_g_per_cm2: 0.031
    thickness_mm: 0.40
    k_covering: 1.71
    length_m: 0.500
    width_m: 0.050
    porous: false              # "non-porous hard-to-deform light"
    bending_rigidity_Nm: 4.0e-5  # ESTIMATE: no published value for Cordura 600D
  3:
    name: heavyweight denim cotton
    f_gripper: 0.35
    areal_mass_g_per_cm2: 0.036
    thickness_mm: 0.74
    k_covering: 1.49
    length_m: 0.500
    width_m: 0.050
    porous: true               # "porous deformable heavy"
    bending_rigidity_Nm: 1.4e-5  # low end of measured denim values (KES), ESTIMATE
  4:
    name: heavyweight natural denim cotton
    f_gripper: 0.44
    areal_mass_g_per_cm2: 0.031
    thickness_mm: 0.62
    k_covering: 1.38
    length_m: 0.500
    width_m: 0.050
    porous: true               # "porous hard-to-deform heavy"
    bending_rigidity_Nm: 2.2e-5  # high end of measured denim values (KES), ESTIMATE
