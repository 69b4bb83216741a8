<?xml version='1.0' encoding='UTF-8'?>
<!-- biopilot: seat accelerations, involuntary inceptor deflections, PAO margins, gearing and
     loop health. Open with PlotJuggler's "Load layout", then stream from ROS 2 (ros2_topic
     streamer) or load a recording (`pilot_node -p record:=run.mcap`, `biopilot sim --mcap`). -->
<root>
 <tabbed_widget name="Main Window" parent="main_window">
  <Tab tab_name="biopilot" containers="1">
   <Container>
    <DockSplitter orientation="-" count="5" sizes="0.2;0.2;0.2;0.2;0.2">
     <DockArea name="Seat acceleration [m/s^2] (/cockpit/accel)">
      <plot style="Lines" mode="TimeSeries" flip_x="false" flip_y="false">
       <range left="0" right="10" top="1" bottom="-1"/>
       <limitY/>
       <curve name="/cockpit/accel/accel/linear/x" color="#1f77b4"/>
       <curve name="/cockpit/accel/accel/linear/y" color="#d62728"/>
       <curve name="/cockpit/accel/accel/linear/z" color="#1ac938"/>
      </plot>
     </DockArea>
     <DockArea name="Involuntary inceptor deflection [rad] (/pilot/inceptors)">
      <plot style="Lines" mode="TimeSeries" flip_x="false" flip_y="false">
       <range left="0" right="10" top="0.01" bottom="-0.01"/>
       <limitY/>
       <curve name="/pilot/inceptors/collective" color="#1f77b4"/>
       <curve name="/pilot/inceptors/cyclic_longitudinal" color="#d62728"/>
       <curve name="/pilot/inceptors/cyclic_lateral" color="#1ac938"/>
      </plot>
     </DockArea>
     <DockArea name="PAO gain margin (/pilot/pao_margin_axes)">
      <plot style="Lines" mode="TimeSeries" flip_x="false" flip_y="false">
       <range left="0" right="10" top="3" bottom="0"/>
       <limitY/>
       <curve name="/pilot/pao_margin_axes/collective_model/gain_margin" color="#1f77b4"/>
       <curve name="/pilot/pao_margin_axes/collective_online/gain_margin" color="#ff7f0e"/>
       <curve name="/pilot/pao_margin_axes/cyclic_longitudinal_online/gain_margin" color="#d62728"/>
       <curve name="/pilot/pao_margin_axes/cyclic_lateral_online/gain_margin" color="#1ac938"/>
       <curve name="/pilot/pao_margin_axes/cyclic_model/gain_margin" color="#9467bd"/>
      </plot>
     </DockArea>
     <DockArea name="Vehicle gearing (/vehicle/gearing_axes)">
      <plot style="Lines" mode="TimeSeries" flip_x="false" flip_y="false">
       <range left="0" right="10" top="2" bottom="0"/>
       <limitY/>
       <curve name="/vehicle/gearing_axes/collective" color="#1f77b4"/>
       <curve name="/vehicle/gearing_axes/cyclic_longitudinal" color="#d62728"/>
       <curve name="/vehicle/gearing_axes/cyclic_lateral" color="#1ac938"/>
      </plot>
     </DockArea>
     <DockArea name="Loop health (/diagnostics)">
      <plot style="Lines" mode="TimeSeries" flip_x="false" flip_y="false">
       <range left="0" right="10" top="100" bottom="0"/>
       <limitY/>
       <curve name="/diagnostics/pilot_node: /biopilot/pilot/step_time_us_p99" color="#1f77b4"/>
       <curve name="/diagnostics/pilot_node: /biopilot/pilot/lateness_us_p99" color="#d62728"/>
       <curve name="/diagnostics/pilot_node: /biopilot/pilot/overruns" color="#ff7f0e"/>
       <curve name="/diagnostics/pilot_node: /biopilot/pilot/media_dropped" color="#9467bd"/>
      </plot>
     </DockArea>
    </DockSplitter>
   </Container>
  </Tab>
  <currentTabIndex index="0"/>
 </tabbed_widget>
 <use_relative_time_offset enabled="1"/>
 <previouslyLoaded_Datafiles/>
 <customMathEquations/>
 <snippets/>
</root>
