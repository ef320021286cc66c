<?xml version="1.0" encoding="UTF-8"?>
<!-- downtown: a 3x3 grid of 200 m blocks. Regenerate downtown.net.xml with gen_networks.sh -->
<nodes>
    <node id="n00" x="0" y="0" type="priority"/>
    <node id="n01" x="0" y="200" type="traffic_light"/>
    <node id="n02" x="0" y="400" type="priority"/>
    <node id="n10" x="200" y="0" type="traffic_light"/>
    <node id="n11" x="200" y="200" type="traffic_light"/>
    <node id="n12" x="200" y="400" type="traffic_light"/>
    <node id="n20" x="400" y="0" type="priority"/>
    <node id="n21" x="400" y="200" type="traffic_light"/>
    <node id="n22" x="400" y="400" type="priority"/>
</nodes>
