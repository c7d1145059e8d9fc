<?xml version="1.0"?>
<package format="2">
  <name>drake_grasp</name>
  <version>0.1.0</version>
  <description>Drake models of drake-grasp: the Barrett BH8 hand (package://drake_grasp/barrett_hand.sdf).</description>
  <maintainer email="dev@drake-grasp.invalid">drake-grasp</maintainer>
  <license>BSD-3-Clause</license>
</package>
