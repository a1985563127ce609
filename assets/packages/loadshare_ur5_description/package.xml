<?xml version="1.0"?>
<!-- The UR5-class arm's collision meshes (coarse: 16-sided prisms inscribed in the URDF's
     cylinders, written by loadshare for its tests and the shipped two_ur5_meshed scenario). -->
<package format="3">
  <name>loadshare_ur5_description</name>
  <version>0.1.0</version>
  <description>Coarse collision meshes of loadshare's UR5-class arm, one per format.</description>
  <maintainer email="dev@loadshare.invalid">loadshare</maintainer>
  <license>Apache-2.0</license>
</package>
