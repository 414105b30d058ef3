<?xml version='1.0' encoding='UTF-8'?>
<root>
 <tabbed_widget parent="main_window" name="Main Window">
  <Tab tab_name="panhard_ros" containers="1">
   <Container>
    <DockSplitter orientation="-" sizes="0.166667;0.166667;0.166667;0.166667;0.166667;0.166667" count="6">
     <DockArea name="roll (rad)">
      <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
       <range top="1" left="0" right="1" bottom="-1"/>
       <limitY/>
       <curve name="/joint_states/sprung_roll/position" color="#1f77b4"/>
       <curve name="/joint_states/unsprung_roll/position" color="#d62728"/>
      </plot>
     </DockArea>
     <DockArea name="lateral (m)">
      <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
       <range top="1" left="0" right="1" bottom="-1"/>
       <limitY/>
       <curve name="/sprung/odometry/pose/pose/position/y" color="#1f77b4"/>
       <curve name="/unsprung/odometry/pose/pose/position/y" color="#d62728"/>
      </plot>
     </DockArea>
     <DockArea name="tyre forces (N)">
      <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
       <range top="1" left="0" right="1" bottom="-1"/>
       <limitY/>
       <curve name="/forces/tyre_left/effort" color="#1f77b4"/>
       <curve name="/forces/tyre_right/effort" color="#d62728"/>
       <curve name="/forces/panhard_rod/effort" color="#2ca02c"/>
      </plot>
     </DockArea>
     <DockArea name="LTR">
      <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
       <range top="1" left="0" right="1" bottom="-1"/>
       <limitY/>
       <curve name="/load_transfer/load_transfer_ratio/position" color="#1f77b4"/>
       <curve name="/load_transfer/warning_threshold/position" color="#d62728"/>
      </plot>
     </DockArea>
     <DockArea name="roll centre (m)">
      <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
       <range top="1" left="0" right="1" bottom="-1"/>
       <limitY/>
       <curve name="/roll_centre/point/y" color="#1f77b4"/>
       <curve name="/roll_centre/point/z" color="#d62728"/>
      </plot>
     </DockArea>
     <DockArea name="RTF">
      <plot mode="TimeSeries" flip_x="false" flip_y="false" style="Lines">
       <range top="1" left="0" right="1" bottom="-1"/>
       <limitY/>
       <curve name="/diagnostics//sim_node//sim_node: simulation/real_time_factor" color="#1f77b4"/>
      </plot>
     </DockArea>
    </DockSplitter>
   </Container>
  </Tab>
  <currentTabIndex index="0"/>
 </tabbed_widget>
 <use_relative_time_offset enabled="1"/>
 <Plugins>
  <plugin ID="DataLoad MCAP"/>
  <plugin ID="ROS2 Topic Subscriber">
   <use_header_stamp value="true"/>
   <selected_topics value="/diagnostics;/forces;/joint_states;/load_transfer;/roll_centre;/sprung/odometry;/unsprung/odometry"/>
  </plugin>
 </Plugins>
 <previouslyLoaded_Datafiles/>
 <customMathEquations/>
 <snippets/>
</root>
