# The dexlift cell without its tool: the SDA10F-like robot on the floor at the world origin and
# the table with the neoprene covering in front of it. The tool (Nano17 + gripper) is added by
# tool_<arm>_<gripper>.dmd.yaml; the strip is added in code (cell/strip.py) for simulation.
# Table: its 1.2 m side along world y, centre at (0.65, -0.40) on the floor: the covering spans
# x 0.25 ... 1.05 m, y -1.00 ... 0.20 m, its top at z = 0.803 m (models/table/README.md).
directives:
- add_model:
    name: sda10f
    file: package://dexlift/sda10f/sda10f.urdf
- add_weld:
    parent: world
    child: sda10f::base_link
- add_model:
    name: table
    file: package://dexlift/table/table.sdf
- add_weld:
    parent: world
    child: table::table
    X_PC:
      translation: [0.65, -0.40, 0.0]
      rotation: !Rpy { deg: [0.0, 0.0, 90.0] }
