<?xml version="1.0" encoding="UTF-8"?>

<net version="1.9" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="250.00,0.00" convBoundary="0.00,0.00,1500.00,500.00" origBoundary="-250.00,0.00,1250.00,500.00" projParameter="!"/>

    <edge id="hw_east" from="se" to="ne" priority="-1" shape="1250.00,0.00 1289.11,3.08 1327.25,12.24 1363.50,27.25 1396.95,47.75 1426.78,73.22 1452.25,103.05 1472.75,136.50 1487.76,172.75 1496.92,210.89 1500.00,250.00 1496.92,289.11 1487.76,327.25 1472.75,363.50 1452.25,396.95 1426.78,426.78 1396.95,452.25 1363.50,472.75 1327.25,487.76 1289.11,496.92 1250.00,500.00">
        <lane id="hw_east_0" index="0" speed="29.06" length="784.59" shape="1250.63,-7.98 1290.37,-4.85 1329.73,4.61 1367.14,20.10 1401.67,41.26 1432.45,67.55 1458.74,98.33 1479.90,132.86 1495.39,170.27 1504.85,209.63 1508.02,250.00 1504.85,290.37 1495.39,329.73 1479.90,367.14 1458.74,401.67 1432.45,432.45 1401.67,458.74 1367.14,479.90 1329.73,495.39 1290.37,504.85 1250.63,507.98"/>
        <lane id="hw_east_1" index="1" speed="29.06" length="784.59" shape="1250.38,-4.79 1289.86,-1.68 1328.74,7.66 1365.69,22.96 1399.78,43.85 1430.18,69.82 1456.15,100.22 1477.04,134.31 1492.34,171.26 1501.68,210.14 1504.81,250.00 1501.68,289.86 1492.34,328.74 1477.04,365.69 1456.15,399.78 1430.18,430.18 1399.78,456.15 1365.69,477.04 1328.74,492.34 1289.86,501.68 1250.38,504.79"/>
        <lane id="hw_east_2" index="2" speed="29.06" length="784.59" shape="1250.13,-1.60 1289.36,1.49 1327.75,10.71 1364.23,25.82 1397.89,46.45 1427.91,72.09 1453.55,102.11 1474.18,135.77 1489.29,172.25 1498.51,210.64 1501.60,250.00 1498.51,289.36 1489.29,327.75 1474.18,364.23 1453.55,397.89 1427.91,427.91 1397.89,453.55 1364.23,474.18 1327.75,489.29 1289.36,498.51 1250.13,501.60"/>
    </edge>
    <edge id="hw_north" from="ne" to="nw" priority="-1">
        <lane id="hw_north_0" index="0" speed="29.06" length="1000.00" shape="1250.00,508.00 250.00,508.00"/>
        <lane id="hw_north_1" index="1" speed="29.06" length="1000.00" shape="1250.00,504.80 250.00,504.80"/>
        <lane id="hw_north_2" index="2" speed="29.06" length="1000.00" shape="1250.00,501.60 250.00,501.60"/>
    </edge>
    <edge id="hw_south" from="sw" to="se" priority="-1">
        <lane id="hw_south_0" index="0" speed="29.06" length="1000.00" shape="250.00,-8.00 1250.00,-8.00"/>
        <lane id="hw_south_1" index="1" speed="29.06" length="1000.00" shape="250.00,-4.80 1250.00,-4.80"/>
        <lane id="hw_south_2" index="2" speed="29.06" length="1000.00" shape="250.00,-1.60 1250.00,-1.60"/>
    </edge>
    <edge id="hw_west" from="nw" to="sw" priority="-1" shape="250.00,500.00 210.89,496.92 172.75,487.76 136.50,472.75 103.05,452.25 73.22,426.78 47.75,396.95 27.25,363.50 12.24,327.25 3.08,289.11 0.00,250.00 3.08,210.89 12.24,172.75 27.25,136.50 47.75,103.05 73.22,73.22 103.05,47.75 136.50,27.25 172.75,12.24 210.89,3.08 250.00,0.00">
        <lane id="hw_west_0" index="0" speed="29.06" length="784.59" shape="249.37,507.98 209.63,504.85 170.27,495.39 132.86,479.90 98.33,458.74 67.55,432.45 41.26,401.67 20.10,367.14 4.61,329.73 -4.85,290.37 -8.02,250.00 -4.85,209.63 4.61,170.27 20.10,132.86 41.26,98.33 67.55,67.55 98.33,41.26 132.86,20.10 170.27,4.61 209.63,-4.85 249.37,-7.98"/>
        <lane id="hw_west_1" index="1" speed="29.06" length="784.59" shape="249.62,504.79 210.14,501.68 171.26,492.34 134.31,477.04 100.22,456.15 69.82,430.18 43.85,399.78 22.96,365.69 7.66,328.74 -1.68,289.86 -4.81,250.00 -1.68,210.14 7.66,171.26 22.96,134.31 43.85,100.22 69.82,69.82 100.22,43.85 134.31,22.96 171.26,7.66 210.14,-1.68 249.62,-4.79"/>
        <lane id="hw_west_2" index="2" speed="29.06" length="784.59" shape="249.87,501.60 210.64,498.51 172.25,489.29 135.77,474.18 102.11,453.55 72.09,427.91 46.45,397.89 25.82,364.23 10.71,327.75 1.49,289.36 -1.60,250.00 1.49,210.64 10.71,172.25 25.82,135.77 46.45,102.11 72.09,72.09 102.11,46.45 135.77,25.82 172.25,10.71 210.64,1.49 249.87,-1.60"/>
    </edge>

    <junction id="ne" type="priority" x="1250.00" y="500.00" incLanes="hw_east_0 hw_east_1 hw_east_2" intLanes="" shape="1250.75,509.57 1250.00,500.00 1250.00,509.60">
        <request index="0" response="000" foes="000"/>
        <request index="1" response="000" foes="000"/>
        <request index="2" response="000" foes="000"/>
    </junction>
    <junction id="nw" type="priority" x="250.00" y="500.00" incLanes="hw_north_0 hw_north_1 hw_north_2" intLanes="" shape="250.00,509.60 250.00,500.00 249.25,509.57">
        <request index="0" response="000" foes="000"/>
        <request index="1" response="000" foes="000"/>
        <request index="2" response="000" foes="000"/>
    </junction>
    <junction id="se" type="priority" x="1250.00" y="0.00" incLanes="hw_south_0 hw_south_1 hw_south_2" intLanes="" shape="1250.00,0.00 1250.75,-9.57 1250.00,-9.60">
        <request index="0" response="000" foes="000"/>
        <request index="1" response="000" foes="000"/>
        <request index="2" response="000" foes="000"/>
    </junction>
    <junction id="sw" type="priority" x="250.00" y="0.00" incLanes="hw_west_0 hw_west_1 hw_west_2" intLanes="" shape="250.00,0.00 250.00,-9.60 249.25,-9.57">
        <request index="0" response="000" foes="000"/>
        <request index="1" response="000" foes="000"/>
        <request index="2" response="000" foes="000"/>
    </junction>

    <connection from="hw_east" to="hw_north" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from="hw_east" to="hw_north" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from="hw_east" to="hw_north" fromLane="2" toLane="2" dir="s" state="M"/>
    <connection from="hw_north" to="hw_west" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from="hw_north" to="hw_west" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from="hw_north" to="hw_west" fromLane="2" toLane="2" dir="s" state="M"/>
    <connection from="hw_south" to="hw_east" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from="hw_south" to="hw_east" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from="hw_south" to="hw_east" fromLane="2" toLane="2" dir="s" state="M"/>
    <connection from="hw_west" to="hw_south" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from="hw_west" to="hw_south" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from="hw_west" to="hw_south" fromLane="2" toLane="2" dir="s" state="M"/>

</net>
