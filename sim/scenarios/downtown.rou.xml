<?xml version="1.0" encoding="UTF-8"?>
<!-- downtown: the ego circles six blocks through four traffic lights; other
     traffic circles with it or crosses the grid. -->
<routes>
    <vType id="car" accel="2.6" decel="4.5" sigma="0.5" length="4.5" minGap="2.5"
           speedFactor="normc(1.0,0.1,0.8,1.2)" color="0.7,0.7,0.9"/>
    <vType id="ego" carFollowModel="ACC" accel="2.0" decel="4.0" tau="1.5" length="4.6"
           minGap="2.5" maxSpeed="13.41" speedFactor="1.3" speedDev="0" color="1,0,0"/>
    <route id="dt_loop" edges="south_st_1 south_st_2 east_ave main_st_1 main_st_2 west_ave" repeat="400"/>
    <flow id="loopers" type="car" route="dt_loop" begin="0" number="4" period="6" departSpeed="max"/>
    <flow id="north_st" type="car" begin="0" end="100000" period="14" from="n02_n12" to="n12_n22" departSpeed="max"/>
    <flow id="main_east" type="car" begin="3" end="100000" period="11" from="n01_n11" to="n11_n21" departSpeed="max"/>
    <flow id="center_north" type="car" begin="5" end="100000" period="13" from="n10_n11" to="n11_n12" departSpeed="max"/>
    <flow id="center_south" type="car" begin="7" end="100000" period="17" from="n12_n11" to="n11_n10" departSpeed="max"/>
    <vehicle id="ego" type="ego" route="dt_loop" depart="30" departSpeed="max"/>
</routes>
