<?xml version="1.0" encoding="UTF-8"?>
<!-- highway: traffic and the ego on the same loop, lap after lap. -->
<routes>
    <vType id="car" accel="2.6" decel="4.5" sigma="0.4" length="4.5" minGap="2.5"
           speedFactor="normc(1.0,0.08,0.8,1.15)" color="0.7,0.7,0.9"/>
    <vType id="truck" vClass="truck" accel="1.0" decel="4.0" length="12" minGap="3"
           maxSpeed="24.6" speedFactor="1" color="0.9,0.9,0.9"/>
    <!-- The ego: SUMO's ACC car-following model; maxSpeed is the ACC set speed
         (62 mph at the start); speedFactor lets the set speed, not the limit, govern.
         lcOvertakeRight: US highway rules, where a car may pass a slower car in the
         left lane on its right. SUMO's default is the European rule, under which the
         ego, kept in its lane, matched a slower car beside it in the left lane and
         held 57 mph with its ACC set to 65 and nothing ahead in its own lane. -->
    <vType id="ego" carFollowModel="ACC" lcOvertakeRight="1" accel="2.0" decel="4.0" tau="1.5" length="4.6"
           minGap="2.5" maxSpeed="27.72" speedFactor="1.3" speedDev="0" color="1,0,0"/>
    <route id="hw_loop" edges="hw_south hw_east hw_north hw_west" repeat="400"/>
    <flow id="cars" type="car" route="hw_loop" begin="0" number="14" period="2.5"
          departLane="random" departSpeed="max"/>
    <flow id="trucks" type="truck" route="hw_loop" begin="1" number="3" period="9"
          departLane="0" departSpeed="max"/>
    <vehicle id="ego" type="ego" route="hw_loop" depart="40" departLane="1" departSpeed="max"/>
</routes>
