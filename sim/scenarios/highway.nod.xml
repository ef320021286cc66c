<?xml version="1.0" encoding="UTF-8"?>
<!-- highway: a closed oval (two 1000 m straights, 250 m-radius bends; a lap of about
     3.6 km, longer than SUMO's 3 km lane look-ahead), counter-clockwise.
     Regenerate highway.net.xml with gen_networks.sh -->
<nodes>
    <node id="sw" x="0" y="0" type="priority"/>
    <node id="se" x="1000" y="0" type="priority"/>
    <node id="ne" x="1000" y="500" type="priority"/>
    <node id="nw" x="0" y="500" type="priority"/>
</nodes>
