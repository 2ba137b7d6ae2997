<mujoco model="tamwg_tmaze">
  <compiler angle="radian"/>
  <option timestep="0.004" integrator="implicitfast"/>
  <visual>
    <global offwidth="640" offheight="480"/>
    <quality offsamples="0"/>
    <headlight ambient="0.55 0.55 0.55" diffuse="0.25 0.25 0.25" specular="0 0 0"/>
  </visual>
  <default>
    <default class="/">
      <geom rgba="0.5 0.5 0.5 1"/>
    </default>
  </default>
  <asset>
    <material name="floor" class="/" specular="0" shininess="0" reflectance="0" rgba="0.35 0.35 0.35 1"/>
    <material name="wall" class="/" specular="0" shininess="0" rgba="0.6 0.6 0.6 1"/>
    <material name="post_red" class="/" emission="1" specular="0" shininess="0" rgba="1 0 0 1"/>
    <material name="post_blue" class="/" emission="1" specular="0" shininess="0" rgba="0 0 1 1"/>
    <material name="post_yellow" class="/" emission="1" specular="0" shininess="0" rgba="1 1 0 1"/>
    <material name="food" class="/" emission="1" specular="0" shininess="0" rgba="0 1 0 0"/>
    <material name="water" class="/" emission="1" specular="0" shininess="0" rgba="0 1 1 0"/>
    <material name="robot" class="/" specular="0" rgba="0.25 0.25 0.25 1"/>
  </asset>
  <worldbody>
    <geom name="floor" class="/" type="plane" size="2.9 4.4 0.1" material="floor"/>
    <light name="top" class="/" directional="true" castshadow="false" pos="0 0 5" dir="0 0 -1" diffuse="0.35 0.35 0.35" specular="0 0 0"/>
    <geom name="wall_0" class="/" type="box" size="0.29 0.02 0.06" material="wall" pos="0 -0.02 0.06"/>
    <geom name="wall_1" class="/" type="box" size="0.02 1.02 0.06" material="wall" pos="0.27 0.98 0.06"/>
    <geom name="wall_2" class="/" type="box" size="0.77 0.02 0.06" material="wall" pos="1.02 1.98 0.06"/>
    <geom name="wall_3" class="/" type="box" size="0.02 0.29 0.06" material="wall" pos="1.77 2.25 0.06"/>
    <geom name="wall_4" class="/" type="box" size="1.79 0.02 0.06" material="wall" pos="0 2.52 0.06"/>
    <geom name="wall_5" class="/" type="box" size="0.02 0.29 0.06" material="wall" pos="-1.77 2.25 0.06"/>
    <geom name="wall_6" class="/" type="box" size="0.77 0.02 0.06" material="wall" pos="-1.02 1.98 0.06"/>
    <geom name="wall_7" class="/" type="box" size="0.02 1.02 0.06" material="wall" pos="-0.27 0.98 0.06"/>
    <geom name="post_red" class="/" type="cylinder" size="0.1 0.6" material="post_red" pos="-1.9 3.4 0.6"/>
    <geom name="post_blue" class="/" type="cylinder" size="0.1 0.6" material="post_blue" pos="1.9 3.4 0.6"/>
    <geom name="post_yellow" class="/" type="cylinder" size="0.1 0.6" material="post_yellow" pos="1.1 0.4 0.6"/>
    <body name="food" pos="0 0 -5" mocap="true">
      <geom name="food" class="/" type="cylinder" contype="0" conaffinity="0" size="0.06 0.06" material="food" pos="0 0 0.06"/>
    </body>
    <body name="water" pos="0 0 -5" mocap="true">
      <geom name="water" class="/" type="cylinder" contype="0" conaffinity="0" size="0.06 0.06" material="water" pos="0 0 0.06"/>
    </body>
    <camera name="overview" class="/" fovy="60" pos="0 1.25 4.5" xyaxes="1 0 0 0 1 0"/>
    <body name="robot" pos="0 0.25 0.035" quat="0.707107 0 0 0.707107">
      <freejoint name="robot_root"/>
      <inertial pos="-0.015 0 0.01" mass="1.5" diaginertia="0.004737 0.004737 0.009075"/>
      <geom name="chassis" class="/" type="cylinder" group="2" size="0.11 0.02" material="robot" mass="0" pos="0 0 0.01"/>
      <geom name="caster" class="/" type="sphere" condim="1" group="2" priority="1" size="0.015" material="robot" friction="0 0 0" mass="0" pos="-0.085 0 -0.02"/>
      <site name="imu" class="/" pos="0 0 0.01" size="0.01"/>
      <camera name="cam_front" class="/" fovy="90.423836" resolution="160 120" pos="0 0 0.065" xyaxes="0 -1 0 0 0 1"/>
      <camera name="cam_left" class="/" fovy="90.423836" resolution="160 120" pos="0 0 0.065" xyaxes="0.95799 0.286803 0 0 0 1"/>
      <camera name="cam_right" class="/" fovy="90.423836" resolution="160 120" pos="0 0 0.065" xyaxes="-0.95799 0.286803 0 0 0 1"/>
      <camera name="range_0" class="/" fovy="7.152669" resolution="16 1" pos="0 0 0.05" xyaxes="0 -1 0 0 0 1"/>
      <camera name="range_1" class="/" fovy="7.152669" resolution="16 1" pos="0 0 0.05" xyaxes="1 0 0 0 0 1"/>
      <camera name="range_2" class="/" fovy="7.152669" resolution="16 1" pos="0 0 0.05" xyaxes="0 1 0 0 0 1"/>
      <camera name="range_3" class="/" fovy="7.152669" resolution="16 1" pos="0 0 0.05" xyaxes="-1 0 0 0 0 1"/>
      <body name="left_wheel" pos="0 0.09 0">
        <joint name="left_wheel_hinge" class="/" type="hinge" axis="0 1 0" armature="0.001" damping="0.001"/>
        <geom name="left_wheel" class="/" type="cylinder" group="2" size="0.035 0.01" material="robot" friction="1 0.005 0.0001" mass="0.08" zaxis="0 1 0"/>
      </body>
      <body name="right_wheel" pos="0 -0.09 0">
        <joint name="right_wheel_hinge" class="/" type="hinge" axis="0 1 0" armature="0.001" damping="0.001"/>
        <geom name="right_wheel" class="/" type="cylinder" group="2" size="0.035 0.01" material="robot" friction="1 0.005 0.0001" mass="0.08" zaxis="0 1 0"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <velocity name="left_motor" class="/" ctrlrange="-15 15" forcerange="-0.12 0.12" joint="left_wheel_hinge" kv="0.5"/>
    <velocity name="right_motor" class="/" ctrlrange="-15 15" forcerange="-0.12 0.12" joint="right_wheel_hinge" kv="0.5"/>
  </actuator>
  <sensor>
    <jointpos name="left_encoder" joint="left_wheel_hinge"/>
    <jointpos name="right_encoder" joint="right_wheel_hinge"/>
    <gyro name="gyro" site="imu"/>
    <rangefinder name="range_0_dist" camera="range_0" data="dist"/>
    <rangefinder name="range_1_dist" camera="range_1" data="dist"/>
    <rangefinder name="range_2_dist" camera="range_2" data="dist"/>
    <rangefinder name="range_3_dist" camera="range_3" data="dist"/>
  </sensor>
</mujoco>

