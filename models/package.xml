<?xml version="1.0"?>
<package format="2">
  <name>dexlift</name>
  <version>0.1.0</version>
  <description>Models of the dexlift robot cell: SDA10F-like robot, ATI Nano17, pneumatic grippers G1/G2, table with neoprene covering, materials.</description>
  <maintainer email="dexlift@example.invalid">dexlift developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
