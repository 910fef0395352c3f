<?xml version="1.0"?>
<!--
  skinbot, the double-frame suction-cup robot of Jiang & Wang, as simple shapes.

  The holding frame stands on the skin at O, the joint axis (the origin of the plane frame
  `surface`: x up the slope, z out of the skin). The moving frame is carried by three joints
  whose positions are those of /joint_states (docs/log.md):
    rotation  revolute about z, θr (rad)
    pitch     revolute about -y, θp (rad): a positive pitch lifts the arm off the skin
    slide     prismatic along the arm, r = k θs (m: the ball screw's stroke, k = lead)
  so that point A, the origin of `inner_frame`, is at
    r (cos θp cos θr, cos θp sin θr, sin θp)
  as in docs/MODEL.md section 2. Every joint origin is at O; the visuals are offset instead.

  Dimensions: cups of 60 mm diameter on a ring of radius 0.15 m (docs/MODEL.md section 9
  defaults), a ball-screw rail of r1 + L = 0.25 m (the paper's r1 = 0.05 m, L = 0.2 m).
  The paper's trajectory puts A 1-2 m from O, far beyond the rail: the inner frame is then
  drawn where the model puts it, off the rail.
-->
<robot name="skinbot">
  <material name="frame">
    <color rgba="0.55 0.6 0.68 1"/>
  </material>
  <material name="cup">
    <color rgba="0.12 0.12 0.14 1"/>
  </material>
  <material name="rail">
    <color rgba="0.8 0.8 0.82 1"/>
  </material>
  <material name="inner">
    <color rgba="0.95 0.55 0.15 1"/>
  </material>

  <link name="holder">
    <visual>
      <origin xyz="0 0 0.035" rpy="0 0 0"/>
      <geometry>
        <box size="0.36 0.36 0.03"/>
      </geometry>
      <material name="frame"/>
    </visual>
    <visual>
      <origin xyz="0.15 0 0.01" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.03" length="0.02"/>
      </geometry>
      <material name="cup"/>
    </visual>
    <visual>
      <origin xyz="-0.15 0 0.01" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.03" length="0.02"/>
      </geometry>
      <material name="cup"/>
    </visual>
    <visual>
      <origin xyz="0 0.15 0.01" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.03" length="0.02"/>
      </geometry>
      <material name="cup"/>
    </visual>
    <visual>
      <origin xyz="0 -0.15 0.01" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.03" length="0.02"/>
      </geometry>
      <material name="cup"/>
    </visual>
  </link>

  <joint name="rotation" type="revolute">
    <parent link="holder"/>
    <child link="turret"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="1000" velocity="10"/>
  </joint>

  <link name="turret">
    <visual>
      <origin xyz="0 0 0.08" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.05" length="0.06"/>
      </geometry>
      <material name="frame"/>
    </visual>
  </link>

  <joint name="pitch" type="revolute">
    <parent link="turret"/>
    <child link="boom"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.5707963" upper="1.5707963" effort="1000" velocity="10"/>
  </joint>

  <link name="boom">
    <visual>
      <origin xyz="0.125 0 0" rpy="0 1.5707963 0"/>
      <geometry>
        <cylinder radius="0.01" length="0.25"/>
      </geometry>
      <material name="rail"/>
    </visual>
  </link>

  <joint name="slide" type="prismatic">
    <parent link="boom"/>
    <child link="inner_frame"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="5" effort="1000" velocity="5"/>
  </joint>

  <link name="inner_frame">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.2 0.15 0.04"/>
      </geometry>
      <material name="inner"/>
    </visual>
  </link>
</robot>
