<mujoco model="ncs_arm scene">
  <include file="ncs_arm.xml"/>
  <statistic center="0 0 0.3" extent="0.8"/>
  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
  </visual>
  <worldbody>
    <light pos="0 0 2" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" pos="0 0 -0.1" rgba="0.2 0.3 0.4 1"/>
  </worldbody>
</mujoco>
