<?xml version="1.0" encoding="UTF-8"?>

<net version="1.9" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="0.00,0.00,400.00,400.00" origBoundary="0.00,0.00,400.00,400.00" projParameter="!"/>

    <edge id=":n00_0" function="internal">
        <lane id=":n00_0_0" index="0" speed="6.08" length="7.74" shape="-1.60,3.20 -1.30,1.10 -0.40,-0.40 1.10,-1.30 3.20,-1.60"/>
    </edge>
    <edge id=":n00_1" function="internal">
        <lane id=":n00_1_0" index="0" speed="3.90" length="2.58" shape="3.20,1.60 2.50,1.70 2.00,2.00 1.70,2.50 1.60,3.20"/>
    </edge>
    <edge id=":n01_0" function="internal">
        <lane id=":n01_0_0" index="0" speed="11.18" length="20.80" shape="-1.60,210.40 -1.60,189.60"/>
    </edge>
    <edge id=":n01_1" function="internal">
        <lane id=":n01_1_0" index="0" speed="8.67" length="5.56" shape="-1.60,210.40 -1.05,205.15 -0.94,204.89"/>
    </edge>
    <edge id=":n01_6" function="internal">
        <lane id=":n01_6_0" index="0" speed="8.67" length="11.29" shape="-0.94,204.89 0.60,201.40 3.35,199.15 7.20,198.40"/>
    </edge>
    <edge id=":n01_2" function="internal">
        <lane id=":n01_2_0" index="0" speed="6.51" length="9.03" shape="7.20,204.80 4.75,205.15 3.00,206.20 1.95,207.95 1.60,210.40"/>
    </edge>
    <edge id=":n01_3" function="internal">
        <lane id=":n01_3_0" index="0" speed="8.67" length="16.85" shape="7.20,201.60 3.35,200.85 0.60,198.60 -1.05,194.85 -1.60,189.60"/>
    </edge>
    <edge id=":n01_4" function="internal">
        <lane id=":n01_4_0" index="0" speed="6.51" length="9.03" shape="1.60,189.60 1.95,192.05 3.00,193.80 4.75,194.85 7.20,195.20"/>
    </edge>
    <edge id=":n01_5" function="internal">
        <lane id=":n01_5_0" index="0" speed="11.18" length="20.80" shape="1.60,189.60 1.60,210.40"/>
    </edge>
    <edge id=":n02_0" function="internal">
        <lane id=":n02_0_0" index="0" speed="6.08" length="7.74" shape="3.20,401.60 1.10,401.30 -0.40,400.40 -1.30,398.90 -1.60,396.80"/>
    </edge>
    <edge id=":n02_1" function="internal">
        <lane id=":n02_1_0" index="0" speed="3.90" length="2.58" shape="1.60,396.80 1.70,397.50 2.00,398.00 2.50,398.30 3.20,398.40"/>
    </edge>
    <edge id=":n10_0" function="internal">
        <lane id=":n10_0_0" index="0" speed="6.51" length="9.03" shape="198.40,7.20 198.05,4.75 197.00,3.00 195.25,1.95 192.80,1.60"/>
    </edge>
    <edge id=":n10_1" function="internal">
        <lane id=":n10_1_0" index="0" speed="8.00" length="14.19" shape="198.40,7.20 198.95,3.35 200.60,0.60 203.35,-1.05 207.20,-1.60"/>
    </edge>
    <edge id=":n10_2" function="internal">
        <lane id=":n10_2_0" index="0" speed="6.51" length="9.03" shape="207.20,1.60 204.75,1.95 203.00,3.00 201.95,4.75 201.60,7.20"/>
    </edge>
    <edge id=":n10_3" function="internal">
        <lane id=":n10_3_0" index="0" speed="11.18" length="14.40" shape="207.20,1.60 192.80,1.60"/>
    </edge>
    <edge id=":n10_4" function="internal">
        <lane id=":n10_4_0" index="0" speed="11.18" length="14.40" shape="192.80,-1.60 207.20,-1.60"/>
    </edge>
    <edge id=":n10_5" function="internal">
        <lane id=":n10_5_0" index="0" speed="8.00" length="4.07" shape="192.80,-1.60 196.65,-1.05 196.80,-0.96"/>
    </edge>
    <edge id=":n10_6" function="internal">
        <lane id=":n10_6_0" index="0" speed="8.00" length="10.13" shape="196.80,-0.96 199.40,0.60 201.05,3.35 201.60,7.20"/>
    </edge>
    <edge id=":n11_0" function="internal">
        <lane id=":n11_0_0" index="0" speed="6.51" length="9.03" shape="198.40,210.40 198.05,207.95 197.00,206.20 195.25,205.15 192.80,204.80"/>
    </edge>
    <edge id=":n11_1" function="internal">
        <lane id=":n11_1_0" index="0" speed="11.18" length="20.80" shape="198.40,210.40 198.40,189.60"/>
    </edge>
    <edge id=":n11_2" function="internal">
        <lane id=":n11_2_0" index="0" speed="8.67" length="5.56" shape="198.40,210.40 198.95,205.15 199.06,204.89"/>
    </edge>
    <edge id=":n11_14" function="internal">
        <lane id=":n11_14_0" index="0" speed="8.67" length="11.29" shape="199.06,204.89 200.60,201.40 203.35,199.15 207.20,198.40"/>
    </edge>
    <edge id=":n11_3" function="internal">
        <lane id=":n11_3_0" index="0" speed="6.51" length="9.03" shape="207.20,204.80 204.75,205.15 203.00,206.20 201.95,207.95 201.60,210.40"/>
    </edge>
    <edge id=":n11_4" function="internal">
        <lane id=":n11_4_0" index="0" speed="15.65" length="14.40" shape="207.20,204.80 192.80,204.80"/>
        <lane id=":n11_4_1" index="1" speed="15.65" length="14.40" shape="207.20,201.60 192.80,201.60"/>
    </edge>
    <edge id=":n11_6" function="internal">
        <lane id=":n11_6_0" index="0" speed="8.67" length="3.71" shape="207.20,201.60 203.56,200.89"/>
    </edge>
    <edge id=":n11_15" function="internal">
        <lane id=":n11_15_0" index="0" speed="8.67" length="13.14" shape="203.56,200.89 203.35,200.85 200.60,198.60 198.95,194.85 198.40,189.60"/>
    </edge>
    <edge id=":n11_7" function="internal">
        <lane id=":n11_7_0" index="0" speed="6.51" length="9.03" shape="201.60,189.60 201.95,192.05 203.00,193.80 204.75,194.85 207.20,195.20"/>
    </edge>
    <edge id=":n11_8" function="internal">
        <lane id=":n11_8_0" index="0" speed="11.18" length="20.80" shape="201.60,189.60 201.60,210.40"/>
    </edge>
    <edge id=":n11_9" function="internal">
        <lane id=":n11_9_0" index="0" speed="8.67" length="5.56" shape="201.60,189.60 201.05,194.85 200.94,195.11"/>
    </edge>
    <edge id=":n11_16" function="internal">
        <lane id=":n11_16_0" index="0" speed="8.67" length="11.29" shape="200.94,195.11 199.40,198.60 196.65,200.85 192.80,201.60"/>
    </edge>
    <edge id=":n11_10" function="internal">
        <lane id=":n11_10_0" index="0" speed="6.51" length="9.03" shape="192.80,195.20 195.25,194.85 197.00,193.80 198.05,192.05 198.40,189.60"/>
    </edge>
    <edge id=":n11_11" function="internal">
        <lane id=":n11_11_0" index="0" speed="15.65" length="14.40" shape="192.80,195.20 207.20,195.20"/>
        <lane id=":n11_11_1" index="1" speed="15.65" length="14.40" shape="192.80,198.40 207.20,198.40"/>
    </edge>
    <edge id=":n11_13" function="internal">
        <lane id=":n11_13_0" index="0" speed="8.67" length="3.71" shape="192.80,198.40 196.44,199.11"/>
    </edge>
    <edge id=":n11_17" function="internal">
        <lane id=":n11_17_0" index="0" speed="8.67" length="13.14" shape="196.44,199.11 196.65,199.15 199.40,201.40 201.05,205.15 201.60,210.40"/>
    </edge>
    <edge id=":n12_0" function="internal">
        <lane id=":n12_0_0" index="0" speed="11.18" length="14.40" shape="207.20,401.60 192.80,401.60"/>
    </edge>
    <edge id=":n12_1" function="internal">
        <lane id=":n12_1_0" index="0" speed="8.00" length="4.07" shape="207.20,401.60 203.35,401.05 203.20,400.96"/>
    </edge>
    <edge id=":n12_6" function="internal">
        <lane id=":n12_6_0" index="0" speed="8.00" length="10.13" shape="203.20,400.96 200.60,399.40 198.95,396.65 198.40,392.80"/>
    </edge>
    <edge id=":n12_2" function="internal">
        <lane id=":n12_2_0" index="0" speed="6.51" length="9.03" shape="201.60,392.80 201.95,395.25 203.00,397.00 204.75,398.05 207.20,398.40"/>
    </edge>
    <edge id=":n12_3" function="internal">
        <lane id=":n12_3_0" index="0" speed="8.00" length="14.19" shape="201.60,392.80 201.05,396.65 199.40,399.40 196.65,401.05 192.80,401.60"/>
    </edge>
    <edge id=":n12_4" function="internal">
        <lane id=":n12_4_0" index="0" speed="6.51" length="9.03" shape="192.80,398.40 195.25,398.05 197.00,397.00 198.05,395.25 198.40,392.80"/>
    </edge>
    <edge id=":n12_5" function="internal">
        <lane id=":n12_5_0" index="0" speed="11.18" length="14.40" shape="192.80,398.40 207.20,398.40"/>
    </edge>
    <edge id=":n20_0" function="internal">
        <lane id=":n20_0_0" index="0" speed="3.90" length="2.58" shape="398.40,3.20 398.30,2.50 398.00,2.00 397.50,1.70 396.80,1.60"/>
    </edge>
    <edge id=":n20_1" function="internal">
        <lane id=":n20_1_0" index="0" speed="6.08" length="7.74" shape="396.80,-1.60 398.90,-1.30 400.40,-0.40 401.30,1.10 401.60,3.20"/>
    </edge>
    <edge id=":n21_0" function="internal">
        <lane id=":n21_0_0" index="0" speed="6.51" length="9.03" shape="398.40,210.40 398.05,207.95 397.00,206.20 395.25,205.15 392.80,204.80"/>
    </edge>
    <edge id=":n21_1" function="internal">
        <lane id=":n21_1_0" index="0" speed="11.18" length="20.80" shape="398.40,210.40 398.40,189.60"/>
    </edge>
    <edge id=":n21_2" function="internal">
        <lane id=":n21_2_0" index="0" speed="11.18" length="20.80" shape="401.60,189.60 401.60,210.40"/>
    </edge>
    <edge id=":n21_3" function="internal">
        <lane id=":n21_3_0" index="0" speed="8.67" length="5.56" shape="401.60,189.60 401.05,194.85 400.94,195.11"/>
    </edge>
    <edge id=":n21_6" function="internal">
        <lane id=":n21_6_0" index="0" speed="8.67" length="11.29" shape="400.94,195.11 399.40,198.60 396.65,200.85 392.80,201.60"/>
    </edge>
    <edge id=":n21_4" function="internal">
        <lane id=":n21_4_0" index="0" speed="6.51" length="9.03" shape="392.80,195.20 395.25,194.85 397.00,193.80 398.05,192.05 398.40,189.60"/>
    </edge>
    <edge id=":n21_5" function="internal">
        <lane id=":n21_5_0" index="0" speed="8.67" length="16.85" shape="392.80,198.40 396.65,199.15 399.40,201.40 401.05,205.15 401.60,210.40"/>
    </edge>
    <edge id=":n22_0" function="internal">
        <lane id=":n22_0_0" index="0" speed="6.08" length="7.74" shape="401.60,396.80 401.30,398.90 400.40,400.40 398.90,401.30 396.80,401.60"/>
    </edge>
    <edge id=":n22_1" function="internal">
        <lane id=":n22_1_0" index="0" speed="3.90" length="2.58" shape="396.80,398.40 397.50,398.30 398.00,398.00 398.30,397.50 398.40,396.80"/>
    </edge>

    <edge id="east_ave" from="n20" to="n21" priority="-1">
        <lane id="east_ave_0" index="0" speed="11.18" length="186.40" shape="401.60,3.20 401.60,189.60"/>
    </edge>
    <edge id="main_st_1" from="n21" to="n11" priority="-1">
        <lane id="main_st_1_0" index="0" speed="15.65" length="185.60" shape="392.80,204.80 207.20,204.80"/>
        <lane id="main_st_1_1" index="1" speed="15.65" length="185.60" shape="392.80,201.60 207.20,201.60"/>
    </edge>
    <edge id="main_st_2" from="n11" to="n01" priority="-1">
        <lane id="main_st_2_0" index="0" speed="15.65" length="185.60" shape="192.80,204.80 7.20,204.80"/>
        <lane id="main_st_2_1" index="1" speed="15.65" length="185.60" shape="192.80,201.60 7.20,201.60"/>
    </edge>
    <edge id="n00_n01" from="n00" to="n01" priority="-1">
        <lane id="n00_n01_0" index="0" speed="11.18" length="186.40" shape="1.60,3.20 1.60,189.60"/>
    </edge>
    <edge id="n01_n02" from="n01" to="n02" priority="-1">
        <lane id="n01_n02_0" index="0" speed="11.18" length="186.40" shape="1.60,210.40 1.60,396.80"/>
    </edge>
    <edge id="n01_n11" from="n01" to="n11" priority="-1">
        <lane id="n01_n11_0" index="0" speed="15.65" length="185.60" shape="7.20,195.20 192.80,195.20"/>
        <lane id="n01_n11_1" index="1" speed="15.65" length="185.60" shape="7.20,198.40 192.80,198.40"/>
    </edge>
    <edge id="n02_n01" from="n02" to="n01" priority="-1">
        <lane id="n02_n01_0" index="0" speed="11.18" length="186.40" shape="-1.60,396.80 -1.60,210.40"/>
    </edge>
    <edge id="n02_n12" from="n02" to="n12" priority="-1">
        <lane id="n02_n12_0" index="0" speed="11.18" length="189.60" shape="3.20,398.40 192.80,398.40"/>
    </edge>
    <edge id="n10_n00" from="n10" to="n00" priority="-1">
        <lane id="n10_n00_0" index="0" speed="11.18" length="189.60" shape="192.80,1.60 3.20,1.60"/>
    </edge>
    <edge id="n10_n11" from="n10" to="n11" priority="-1">
        <lane id="n10_n11_0" index="0" speed="11.18" length="182.40" shape="201.60,7.20 201.60,189.60"/>
    </edge>
    <edge id="n11_n10" from="n11" to="n10" priority="-1">
        <lane id="n11_n10_0" index="0" speed="11.18" length="182.40" shape="198.40,189.60 198.40,7.20"/>
    </edge>
    <edge id="n11_n12" from="n11" to="n12" priority="-1">
        <lane id="n11_n12_0" index="0" speed="11.18" length="182.40" shape="201.60,210.40 201.60,392.80"/>
    </edge>
    <edge id="n11_n21" from="n11" to="n21" priority="-1">
        <lane id="n11_n21_0" index="0" speed="15.65" length="185.60" shape="207.20,195.20 392.80,195.20"/>
        <lane id="n11_n21_1" index="1" speed="15.65" length="185.60" shape="207.20,198.40 392.80,198.40"/>
    </edge>
    <edge id="n12_n02" from="n12" to="n02" priority="-1">
        <lane id="n12_n02_0" index="0" speed="11.18" length="189.60" shape="192.80,401.60 3.20,401.60"/>
    </edge>
    <edge id="n12_n11" from="n12" to="n11" priority="-1">
        <lane id="n12_n11_0" index="0" speed="11.18" length="182.40" shape="198.40,392.80 198.40,210.40"/>
    </edge>
    <edge id="n12_n22" from="n12" to="n22" priority="-1">
        <lane id="n12_n22_0" index="0" speed="11.18" length="189.60" shape="207.20,398.40 396.80,398.40"/>
    </edge>
    <edge id="n20_n10" from="n20" to="n10" priority="-1">
        <lane id="n20_n10_0" index="0" speed="11.18" length="189.60" shape="396.80,1.60 207.20,1.60"/>
    </edge>
    <edge id="n21_n20" from="n21" to="n20" priority="-1">
        <lane id="n21_n20_0" index="0" speed="11.18" length="186.40" shape="398.40,189.60 398.40,3.20"/>
    </edge>
    <edge id="n21_n22" from="n21" to="n22" priority="-1">
        <lane id="n21_n22_0" index="0" speed="11.18" length="186.40" shape="401.60,210.40 401.60,396.80"/>
    </edge>
    <edge id="n22_n12" from="n22" to="n12" priority="-1">
        <lane id="n22_n12_0" index="0" speed="11.18" length="189.60" shape="396.80,401.60 207.20,401.60"/>
    </edge>
    <edge id="n22_n21" from="n22" to="n21" priority="-1">
        <lane id="n22_n21_0" index="0" speed="11.18" length="186.40" shape="398.40,396.80 398.40,210.40"/>
    </edge>
    <edge id="south_st_1" from="n00" to="n10" priority="-1">
        <lane id="south_st_1_0" index="0" speed="11.18" length="189.60" shape="3.20,-1.60 192.80,-1.60"/>
    </edge>
    <edge id="south_st_2" from="n10" to="n20" priority="-1">
        <lane id="south_st_2_0" index="0" speed="11.18" length="189.60" shape="207.20,-1.60 396.80,-1.60"/>
    </edge>
    <edge id="west_ave" from="n01" to="n00" priority="-1">
        <lane id="west_ave_0" index="0" speed="11.18" length="186.40" shape="-1.60,189.60 -1.60,3.20"/>
    </edge>

    <tlLogic id="n01" type="static" programID="0" offset="0">
        <phase duration="42" state="GgrrGG"/>
        <phase duration="3"  state="yyrryy"/>
        <phase duration="42" state="rrGGGr"/>
        <phase duration="3"  state="rryyyr"/>
    </tlLogic>
    <tlLogic id="n10" type="static" programID="0" offset="0">
        <phase duration="42" state="rrGGGg"/>
        <phase duration="3"  state="rryyyy"/>
        <phase duration="42" state="GGGrrr"/>
        <phase duration="3"  state="yyyrrr"/>
    </tlLogic>
    <tlLogic id="n11" type="static" programID="0" offset="0">
        <phase duration="42" state="rrrGGGgrrrGGGg"/>
        <phase duration="3"  state="rrryyyyrrryyyy"/>
        <phase duration="42" state="GGgrrrrGGgrrrr"/>
        <phase duration="3"  state="yyyrrrryyyrrrr"/>
    </tlLogic>
    <tlLogic id="n12" type="static" programID="0" offset="0">
        <phase duration="42" state="GgrrGG"/>
        <phase duration="3"  state="yyrryy"/>
        <phase duration="42" state="rrGGGr"/>
        <phase duration="3"  state="rryyyr"/>
    </tlLogic>
    <tlLogic id="n21" type="static" programID="0" offset="0">
        <phase duration="42" state="GGGgrr"/>
        <phase duration="3"  state="yyyyrr"/>
        <phase duration="42" state="GrrrGG"/>
        <phase duration="3"  state="yrrryy"/>
    </tlLogic>

    <junction id="n00" type="priority" x="0.00" y="0.00" incLanes="west_ave_0 n10_n00_0" intLanes=":n00_0_0 :n00_1_0" shape="-3.20,3.20 3.20,3.20 3.20,-3.20 -0.36,-2.49 -1.60,-1.60 -2.49,-0.36 -3.02,1.24">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="n01" type="traffic_light" x="0.00" y="200.00" incLanes="n02_n01_0 main_st_2_0 main_st_2_1 n00_n01_0" intLanes=":n01_0_0 :n01_6_0 :n01_2_0 :n01_3_0 :n01_4_0 :n01_5_0" shape="-3.20,210.40 3.20,210.40 3.64,208.18 4.20,207.40 4.98,206.84 5.98,206.51 7.20,206.40 7.20,193.60 4.98,193.16 4.20,192.60 3.64,191.82 3.31,190.82 3.20,189.60 -3.20,189.60">
        <request index="0" response="000000" foes="001000" cont="0"/>
        <request index="1" response="100000" foes="101000" cont="1"/>
        <request index="2" response="100000" foes="100000" cont="0"/>
        <request index="3" response="100011" foes="100011" cont="0"/>
        <request index="4" response="000000" foes="000000" cont="0"/>
        <request index="5" response="000000" foes="001110" cont="0"/>
    </junction>
    <junction id="n02" type="priority" x="0.00" y="400.00" incLanes="n12_n02_0 n01_n02_0" intLanes=":n02_0_0 :n02_1_0" shape="3.20,403.20 3.20,396.80 -3.20,396.80 -2.49,400.36 -1.60,401.60 -0.36,402.49 1.24,403.02">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="n10" type="traffic_light" x="200.00" y="0.00" incLanes="n11_n10_0 n20_n10_0 south_st_1_0" intLanes=":n10_0_0 :n10_1_0 :n10_2_0 :n10_3_0 :n10_4_0 :n10_6_0" shape="196.80,7.20 203.20,7.20 203.64,4.98 204.20,4.20 204.98,3.64 205.98,3.31 207.20,3.20 207.20,-3.20 192.80,-3.20 192.80,3.20 195.02,3.64 195.80,4.20 196.36,4.98 196.69,5.98">
        <request index="0" response="001000" foes="001000" cont="0"/>
        <request index="1" response="111000" foes="111000" cont="0"/>
        <request index="2" response="000000" foes="100000" cont="0"/>
        <request index="3" response="000000" foes="100011" cont="0"/>
        <request index="4" response="000000" foes="000010" cont="0"/>
        <request index="5" response="001100" foes="001110" cont="1"/>
    </junction>
    <junction id="n11" type="traffic_light" x="200.00" y="200.00" incLanes="n12_n11_0 main_st_1_0 main_st_1_1 n10_n11_0 n01_n11_0 n01_n11_1" intLanes=":n11_0_0 :n11_1_0 :n11_14_0 :n11_3_0 :n11_4_0 :n11_4_1 :n11_15_0 :n11_7_0 :n11_8_0 :n11_16_0 :n11_10_0 :n11_11_0 :n11_11_1 :n11_17_0" shape="196.80,210.40 203.20,210.40 203.64,208.18 204.20,207.40 204.98,206.84 205.98,206.51 207.20,206.40 207.20,193.60 204.98,193.16 204.20,192.60 203.64,191.82 203.31,190.82 203.20,189.60 196.80,189.60 196.36,191.82 195.80,192.60 195.02,193.16 194.02,193.49 192.80,193.60 192.80,206.40 195.02,206.84 195.80,207.40 196.36,208.18 196.69,209.18">
        <request index="0"  response="00000000110000" foes="00000000110000" cont="0"/>
        <request index="1"  response="11110001110000" foes="11111001110000" cont="0"/>
        <request index="2"  response="11100101110000" foes="11100101110000" cont="1"/>
        <request index="3"  response="00000000000000" foes="10000100000000" cont="0"/>
        <request index="4"  response="00001000000100" foes="10001100000111" cont="0"/>
        <request index="5"  response="00001000000100" foes="10001100000111" cont="0"/>
        <request index="6"  response="01111000000100" foes="01111100000110" cont="1"/>
        <request index="7"  response="01100000000000" foes="01100000000000" cont="0"/>
        <request index="8"  response="11100001111000" foes="11100001111100" cont="0"/>
        <request index="9"  response="11100001110010" foes="11100001110010" cont="1"/>
        <request index="10" response="00000000000000" foes="00000001000010" cont="0"/>
        <request index="11" response="00001000000100" foes="00001111000110" cont="0"/>
        <request index="12" response="00001000000100" foes="00001111000110" cont="0"/>
        <request index="13" response="00001000111100" foes="00001100111110" cont="1"/>
    </junction>
    <junction id="n12" type="traffic_light" x="200.00" y="400.00" incLanes="n22_n12_0 n11_n12_0 n02_n12_0" intLanes=":n12_0_0 :n12_6_0 :n12_2_0 :n12_3_0 :n12_4_0 :n12_5_0" shape="207.20,403.20 207.20,396.80 204.98,396.36 204.20,395.80 203.64,395.02 203.31,394.02 203.20,392.80 196.80,392.80 196.36,395.02 195.80,395.80 195.02,396.36 194.02,396.69 192.80,396.80 192.80,403.20">
        <request index="0" response="000000" foes="001000" cont="0"/>
        <request index="1" response="110000" foes="111000" cont="1"/>
        <request index="2" response="100000" foes="100000" cont="0"/>
        <request index="3" response="100011" foes="100011" cont="0"/>
        <request index="4" response="000000" foes="000010" cont="0"/>
        <request index="5" response="000000" foes="001110" cont="0"/>
    </junction>
    <junction id="n20" type="priority" x="400.00" y="0.00" incLanes="n21_n20_0 south_st_2_0" intLanes=":n20_0_0 :n20_1_0" shape="396.80,3.20 403.20,3.20 402.49,-0.36 401.60,-1.60 400.36,-2.49 398.76,-3.02 396.80,-3.20">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="n21" type="traffic_light" x="400.00" y="200.00" incLanes="n22_n21_0 east_ave_0 n11_n21_0 n11_n21_1" intLanes=":n21_0_0 :n21_1_0 :n21_2_0 :n21_6_0 :n21_4_0 :n21_5_0" shape="396.80,210.40 403.20,210.40 403.20,189.60 396.80,189.60 396.36,191.82 395.80,192.60 395.02,193.16 394.02,193.49 392.80,193.60 392.80,206.40 395.02,206.84 395.80,207.40 396.36,208.18 396.69,209.18">
        <request index="0" response="000000" foes="000000" cont="0"/>
        <request index="1" response="000000" foes="111000" cont="0"/>
        <request index="2" response="000000" foes="100000" cont="0"/>
        <request index="3" response="000010" foes="100010" cont="1"/>
        <request index="4" response="000010" foes="000010" cont="0"/>
        <request index="5" response="001110" foes="001110" cont="0"/>
    </junction>
    <junction id="n22" type="priority" x="400.00" y="400.00" incLanes="n21_n22_0 n12_n22_0" intLanes=":n22_0_0 :n22_1_0" shape="403.20,396.80 396.80,396.80 396.80,403.20 400.36,402.49 401.60,401.60 402.49,400.36 403.02,398.76">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>

    <junction id=":n01_6_0" type="internal" x="-0.94" y="204.89" incLanes=":n01_1_0 n00_n01_0" intLanes=":n01_3_0 :n01_5_0"/>
    <junction id=":n10_6_0" type="internal" x="196.80" y="-0.96" incLanes=":n10_5_0 n20_n10_0" intLanes=":n10_1_0 :n10_2_0 :n10_3_0"/>
    <junction id=":n11_14_0" type="internal" x="199.06" y="204.89" incLanes=":n11_2_0 n10_n11_0" intLanes=":n11_4_0 :n11_4_1 :n11_6_0 :n11_7_0 :n11_8_0 :n11_11_0 :n11_11_1 :n11_13_0"/>
    <junction id=":n11_15_0" type="internal" x="203.56" y="200.89" incLanes=":n11_6_0 n01_n11_0 n01_n11_1" intLanes=":n11_1_0 :n11_2_0 :n11_8_0 :n11_9_0 :n11_10_0 :n11_11_0 :n11_11_1"/>
    <junction id=":n11_16_0" type="internal" x="200.94" y="195.11" incLanes=":n11_9_0 n12_n11_0" intLanes=":n11_0_0 :n11_1_0 :n11_4_0 :n11_4_1 :n11_6_0 :n11_11_0 :n11_11_1 :n11_13_0"/>
    <junction id=":n11_17_0" type="internal" x="196.44" y="199.11" incLanes=":n11_13_0 main_st_1_0 main_st_1_1" intLanes=":n11_1_0 :n11_2_0 :n11_3_0 :n11_4_0 :n11_4_1 :n11_8_0 :n11_9_0"/>
    <junction id=":n12_6_0" type="internal" x="203.20" y="400.96" incLanes=":n12_1_0 n02_n12_0" intLanes=":n12_3_0 :n12_4_0 :n12_5_0"/>
    <junction id=":n21_6_0" type="internal" x="400.94" y="195.11" incLanes=":n21_3_0 n22_n21_0" intLanes=":n21_1_0 :n21_5_0"/>

    <connection from="east_ave" to="n21_n22" fromLane="0" toLane="0" via=":n21_2_0" tl="n21" linkIndex="2" dir="s" state="O"/>
    <connection from="east_ave" to="main_st_1" fromLane="0" toLane="1" via=":n21_3_0" tl="n21" linkIndex="3" dir="l" state="o"/>
    <connection from="main_st_1" to="n11_n12" fromLane="0" toLane="0" via=":n11_3_0" tl="n11" linkIndex="3" dir="r" state="O"/>
    <connection from="main_st_1" to="main_st_2" fromLane="0" toLane="0" via=":n11_4_0" tl="n11" linkIndex="4" dir="s" state="O"/>
    <connection from="main_st_1" to="main_st_2" fromLane="1" toLane="1" via=":n11_4_1" tl="n11" linkIndex="5" dir="s" state="O"/>
    <connection from="main_st_1" to="n11_n10" fromLane="1" toLane="0" via=":n11_6_0" tl="n11" linkIndex="6" dir="l" state="o"/>
    <connection from="main_st_2" to="n01_n02" fromLane="0" toLane="0" via=":n01_2_0" tl="n01" linkIndex="2" dir="r" state="o"/>
    <connection from="main_st_2" to="west_ave" fromLane="1" toLane="0" via=":n01_3_0" tl="n01" linkIndex="3" dir="l" state="o"/>
    <connection from="n00_n01" to="n01_n11" fromLane="0" toLane="0" via=":n01_4_0" tl="n01" linkIndex="4" dir="r" state="O"/>
    <connection from="n00_n01" to="n01_n02" fromLane="0" toLane="0" via=":n01_5_0" tl="n01" linkIndex="5" dir="s" state="O"/>
    <connection from="n01_n02" to="n02_n12" fromLane="0" toLane="0" via=":n02_1_0" dir="r" state="M"/>
    <connection from="n01_n11" to="n11_n10" fromLane="0" toLane="0" via=":n11_10_0" tl="n11" linkIndex="10" dir="r" state="O"/>
    <connection from="n01_n11" to="n11_n21" fromLane="0" toLane="0" via=":n11_11_0" tl="n11" linkIndex="11" dir="s" state="O"/>
    <connection from="n01_n11" to="n11_n21" fromLane="1" toLane="1" via=":n11_11_1" tl="n11" linkIndex="12" dir="s" state="O"/>
    <connection from="n01_n11" to="n11_n12" fromLane="1" toLane="0" via=":n11_13_0" tl="n11" linkIndex="13" dir="l" state="o"/>
    <connection from="n02_n01" to="west_ave" fromLane="0" toLane="0" via=":n01_0_0" tl="n01" linkIndex="0" dir="s" state="O"/>
    <connection from="n02_n01" to="n01_n11" fromLane="0" toLane="1" via=":n01_1_0" tl="n01" linkIndex="1" dir="l" state="o"/>
    <connection from="n02_n12" to="n12_n11" fromLane="0" toLane="0" via=":n12_4_0" tl="n12" linkIndex="4" dir="r" state="O"/>
    <connection from="n02_n12" to="n12_n22" fromLane="0" toLane="0" via=":n12_5_0" tl="n12" linkIndex="5" dir="s" state="O"/>
    <connection from="n10_n00" to="n00_n01" fromLane="0" toLane="0" via=":n00_1_0" dir="r" state="M"/>
    <connection from="n10_n11" to="n11_n21" fromLane="0" toLane="0" via=":n11_7_0" tl="n11" linkIndex="7" dir="r" state="o"/>
    <connection from="n10_n11" to="n11_n12" fromLane="0" toLane="0" via=":n11_8_0" tl="n11" linkIndex="8" dir="s" state="o"/>
    <connection from="n10_n11" to="main_st_2" fromLane="0" toLane="1" via=":n11_9_0" tl="n11" linkIndex="9" dir="l" state="o"/>
    <connection from="n11_n10" to="n10_n00" fromLane="0" toLane="0" via=":n10_0_0" tl="n10" linkIndex="0" dir="r" state="o"/>
    <connection from="n11_n10" to="south_st_2" fromLane="0" toLane="0" via=":n10_1_0" tl="n10" linkIndex="1" dir="l" state="o"/>
    <connection from="n11_n12" to="n12_n22" fromLane="0" toLane="0" via=":n12_2_0" tl="n12" linkIndex="2" dir="r" state="o"/>
    <connection from="n11_n12" to="n12_n02" fromLane="0" toLane="0" via=":n12_3_0" tl="n12" linkIndex="3" dir="l" state="o"/>
    <connection from="n11_n21" to="n21_n20" fromLane="0" toLane="0" via=":n21_4_0" tl="n21" linkIndex="4" dir="r" state="o"/>
    <connection from="n11_n21" to="n21_n22" fromLane="1" toLane="0" via=":n21_5_0" tl="n21" linkIndex="5" dir="l" state="o"/>
    <connection from="n12_n02" to="n02_n01" fromLane="0" toLane="0" via=":n02_0_0" dir="l" state="M"/>
    <connection from="n12_n11" to="main_st_2" fromLane="0" toLane="0" via=":n11_0_0" tl="n11" linkIndex="0" dir="r" state="o"/>
    <connection from="n12_n11" to="n11_n10" fromLane="0" toLane="0" via=":n11_1_0" tl="n11" linkIndex="1" dir="s" state="o"/>
    <connection from="n12_n11" to="n11_n21" fromLane="0" toLane="1" via=":n11_2_0" tl="n11" linkIndex="2" dir="l" state="o"/>
    <connection from="n12_n22" to="n22_n21" fromLane="0" toLane="0" via=":n22_1_0" dir="r" state="M"/>
    <connection from="n20_n10" to="n10_n11" fromLane="0" toLane="0" via=":n10_2_0" tl="n10" linkIndex="2" dir="r" state="O"/>
    <connection from="n20_n10" to="n10_n00" fromLane="0" toLane="0" via=":n10_3_0" tl="n10" linkIndex="3" dir="s" state="O"/>
    <connection from="n21_n20" to="n20_n10" fromLane="0" toLane="0" via=":n20_0_0" dir="r" state="M"/>
    <connection from="n21_n22" to="n22_n12" fromLane="0" toLane="0" via=":n22_0_0" dir="l" state="M"/>
    <connection from="n22_n12" to="n12_n02" fromLane="0" toLane="0" via=":n12_0_0" tl="n12" linkIndex="0" dir="s" state="O"/>
    <connection from="n22_n12" to="n12_n11" fromLane="0" toLane="0" via=":n12_1_0" tl="n12" linkIndex="1" dir="l" state="o"/>
    <connection from="n22_n21" to="main_st_1" fromLane="0" toLane="0" via=":n21_0_0" tl="n21" linkIndex="0" dir="r" state="O"/>
    <connection from="n22_n21" to="n21_n20" fromLane="0" toLane="0" via=":n21_1_0" tl="n21" linkIndex="1" dir="s" state="O"/>
    <connection from="south_st_1" to="south_st_2" fromLane="0" toLane="0" via=":n10_4_0" tl="n10" linkIndex="4" dir="s" state="O"/>
    <connection from="south_st_1" to="n10_n11" fromLane="0" toLane="0" via=":n10_5_0" tl="n10" linkIndex="5" dir="l" state="o"/>
    <connection from="south_st_2" to="east_ave" fromLane="0" toLane="0" via=":n20_1_0" dir="l" state="M"/>
    <connection from="west_ave" to="south_st_1" fromLane="0" toLane="0" via=":n00_0_0" dir="l" state="M"/>

    <connection from=":n00_0" to="south_st_1" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":n00_1" to="n00_n01" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":n01_0" to="west_ave" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n01_1" to="n01_n11" fromLane="0" toLane="1" via=":n01_6_0" dir="l" state="m"/>
    <connection from=":n01_6" to="n01_n11" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":n01_2" to="n01_n02" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":n01_3" to="west_ave" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":n01_4" to="n01_n11" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":n01_5" to="n01_n02" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n02_0" to="n02_n01" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":n02_1" to="n02_n12" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":n10_0" to="n10_n00" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":n10_1" to="south_st_2" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":n10_2" to="n10_n11" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":n10_3" to="n10_n00" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n10_4" to="south_st_2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n10_5" to="n10_n11" fromLane="0" toLane="0" via=":n10_6_0" dir="l" state="m"/>
    <connection from=":n10_6" to="n10_n11" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":n11_0" to="main_st_2" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":n11_1" to="n11_n10" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n11_2" to="n11_n21" fromLane="0" toLane="1" via=":n11_14_0" dir="l" state="m"/>
    <connection from=":n11_14" to="n11_n21" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":n11_3" to="n11_n12" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":n11_4" to="main_st_2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n11_4" to="main_st_2" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":n11_6" to="n11_n10" fromLane="0" toLane="0" via=":n11_15_0" dir="l" state="m"/>
    <connection from=":n11_15" to="n11_n10" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":n11_7" to="n11_n21" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":n11_8" to="n11_n12" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n11_9" to="main_st_2" fromLane="0" toLane="1" via=":n11_16_0" dir="l" state="m"/>
    <connection from=":n11_16" to="main_st_2" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":n11_10" to="n11_n10" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":n11_11" to="n11_n21" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n11_11" to="n11_n21" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":n11_13" to="n11_n12" fromLane="0" toLane="0" via=":n11_17_0" dir="l" state="m"/>
    <connection from=":n11_17" to="n11_n12" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":n12_0" to="n12_n02" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n12_1" to="n12_n11" fromLane="0" toLane="0" via=":n12_6_0" dir="l" state="m"/>
    <connection from=":n12_6" to="n12_n11" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":n12_2" to="n12_n22" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":n12_3" to="n12_n02" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":n12_4" to="n12_n11" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":n12_5" to="n12_n22" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n20_0" to="n20_n10" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":n20_1" to="east_ave" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":n21_0" to="main_st_1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":n21_1" to="n21_n20" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n21_2" to="n21_n22" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":n21_3" to="main_st_1" fromLane="0" toLane="1" via=":n21_6_0" dir="l" state="m"/>
    <connection from=":n21_6" to="main_st_1" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":n21_4" to="n21_n20" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":n21_5" to="n21_n22" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":n22_0" to="n22_n12" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":n22_1" to="n22_n21" fromLane="0" toLane="0" dir="r" state="M"/>

</net>
