-- A journal written by GENIoS before the planner rename (commit 59f3ccc), its plans' planner
-- spelled "genios": genios simulate --config config/sim-grays-reef-mooring.yaml --hours 5 --state-dir D,
-- then sqlite3 D/state/journal.sqlite .dump (the application id, which a dump leaves out, first).
PRAGMA application_id = 1195724361;
BEGIN TRANSACTION;
CREATE TABLE alert_deliveries (
    id INTEGER PRIMARY KEY,
    alert_id INTEGER NOT NULL REFERENCES alerts (id),
    channel TEXT NOT NULL,
    state TEXT NOT NULL,
    attempts INTEGER NOT NULL,
    last_error TEXT,
    updated_at TEXT NOT NULL,
    UNIQUE (alert_id, channel)
);
CREATE TABLE alerts (
    id INTEGER PRIMARY KEY,
    glider TEXT NOT NULL,
    kind TEXT NOT NULL,
    key TEXT NOT NULL,
    event TEXT NOT NULL,
    state TEXT NOT NULL,
    time TEXT NOT NULL,
    text TEXT NOT NULL,
    details TEXT NOT NULL
);
CREATE TABLE decisions (
    id INTEGER PRIMARY KEY,
    time TEXT NOT NULL,
    glider TEXT NOT NULL,
    kind TEXT NOT NULL,
    reason TEXT NOT NULL,
    plan_id INTEGER,
    details TEXT NOT NULL
);
INSERT INTO "decisions" VALUES(1,'2023-03-10T00:00:00Z','usf-sam','mode','initial mode autonomous from the configuration',NULL,'{"by": "config", "from": null, "to": "autonomous"}');
INSERT INTO "decisions" VALUES(2,'2023-03-10T00:01:10Z','usf-sam','surfacing','surfacing at 31.39995 -80.87002 (fix 2023-03-10T00:00:30Z), 70.84 km from target 1',NULL,'{"surfacing_id": 1}');
INSERT INTO "decisions" VALUES(3,'2023-03-10T00:01:10Z','usf-sam','plan proposed','passed the safety check (6 waypoints)',1,'{"sha256": "4ad696b5dad3ed7dd96df73808b18476a1937ffb3329bec4b3973f580d32ac02"}');
INSERT INTO "decisions" VALUES(4,'2023-03-10T00:01:10Z','usf-sam','plan uploading','autonomous mode: passed the safety check; uploading goto_l10.ma to /tmp/pl/old-s/dockserver/usf-sam',1,'{}');
INSERT INTO "decisions" VALUES(5,'2023-03-10T00:01:10Z','usf-sam','plan verified','in to-glider, read back with SHA-256 4ad696b5dad3',1,'{"sha256": "4ad696b5dad3ed7dd96df73808b18476a1937ffb3329bec4b3973f580d32ac02"}');
INSERT INTO "decisions" VALUES(6,'2023-03-10T00:09:00Z','usf-sam','plan delivered','the glider took it: archived as 20230310T000900_goto_l10.ma and logged as sent',1,'{}');
INSERT INTO "decisions" VALUES(7,'2023-03-10T00:09:00Z','usf-sam','mafiles re-read','the glider re-read its mafiles (usf-sam_20230310T000110_network_net_0.log:375)',NULL,'{}');
INSERT INTO "decisions" VALUES(8,'2023-03-10T03:59:20Z','usf-sam','surfacing','surfacing at 31.40950 -80.84568 (fix 2023-03-10T03:58:39.751400Z), 68.73 km from target 1, 1440 m from where the engine predicted it (genios)',NULL,'{"current_mps": [-0.173, 0.1001], "flying": {"file": "goto_l10.ma", "index": 0, "line": "GENIoS plan #1: 6 waypoints, heading for #0 (31.3772 N 80.8023 W); sent by GENIoS (plan #1, delivered)", "list_when_wpt_dist_m": 100.0, "num_legs_to_run": -2, "plan_id": 1, "sent_by": "sent by GENIoS (plan #1, delivered)", "source": "genios", "surfacing_id": 1, "waypoints": [[31.377238333333334, -80.80228333333334], [31.415829999999996, -80.77439], [31.358366666666665, -80.66999000000001], [31.365348333333333, -80.70161666666667], [31.396275, -80.64545], [31.341001666666664, -80.54923000000001]]}, "heading_bias_deg": 0.0, "heading_miss_deg": -1.2, "miss_m": 1439.8, "predicted": [31.39698874569147, -80.84177380569012], "run_fraction": 1.0, "speed_mps": 0.28, "surfacing_id": 2}');
INSERT INTO "decisions" VALUES(9,'2023-03-10T03:59:20Z','usf-sam','plan proposed','passed the safety check (6 waypoints)',2,'{"sha256": "dc94ce0b92dc32bf3ff1e84cde7021c14d29880118a548df9d1ed9121d451f81"}');
INSERT INTO "decisions" VALUES(10,'2023-03-10T03:59:20Z','usf-sam','plan uploading','autonomous mode: passed the safety check; uploading goto_l10.ma to /tmp/pl/old-s/dockserver/usf-sam',2,'{}');
INSERT INTO "decisions" VALUES(11,'2023-03-10T03:59:20Z','usf-sam','plan verified','in to-glider, read back with SHA-256 dc94ce0b92dc',2,'{"sha256": "dc94ce0b92dc32bf3ff1e84cde7021c14d29880118a548df9d1ed9121d451f81"}');
INSERT INTO "decisions" VALUES(12,'2023-03-10T04:07:10Z','usf-sam','plan delivered','the glider took it: archived as 20230310T040709_goto_l10.ma and logged as sent',2,'{}');
INSERT INTO "decisions" VALUES(13,'2023-03-10T04:07:10Z','usf-sam','mafiles re-read','the glider re-read its mafiles (usf-sam_20230310T035919_network_net_0.log:429)',NULL,'{}');
CREATE TABLE flow_estimates (
    id INTEGER PRIMARY KEY,
    glider TEXT NOT NULL,
    surfacing_id INTEGER NOT NULL REFERENCES surfacings (id),
    source TEXT NOT NULL,
    time TEXT NOT NULL,
    lat REAL NOT NULL,
    lon REAL NOT NULL,
    u_mps REAL NOT NULL,
    v_mps REAL NOT NULL,
    UNIQUE (surfacing_id, source)
);
INSERT INTO "flow_estimates" VALUES(1,'usf-sam',2,'glider','2023-03-10T03:58:39.751400Z',31.4095,-8.08456833333333264608e+01,-0.0429423285310144,0.157693006163777);
CREATE TABLE glider_state (
    glider TEXT NOT NULL,
    key TEXT NOT NULL,
    value TEXT NOT NULL,
    PRIMARY KEY (glider, key)
);
INSERT INTO "glider_state" VALUES('usf-sam','forecast_trust','{"large": false, "state": "trusted"}');
INSERT INTO "glider_state" VALUES('usf-sam','target_index','0');
INSERT INTO "glider_state" VALUES('usf-sam','vehicle','{"dives": 1, "heading_bias_deg": 0.0, "interval_h": 4.2, "learned": false, "line": "speed 0.28 m/s, a surfacing every 4.2 h as configured (1 usable dive so far, 3 needed)", "miss_p90_m": 1439.8, "skipped": [], "speed_mps": 0.28, "surface_min": 12.0, "underwater_h": 4.0}');
INSERT INTO "glider_state" VALUES('usf-sam','archive_seen','"20230310T040709_goto_l10.ma"');
INSERT INTO "glider_state" VALUES('usf-sam','flying','{"before": {"file": "goto_l10.ma", "index": 0, "line": "GENIoS plan #1: 6 waypoints, heading for #0 (31.3772 N 80.8023 W); sent by GENIoS (plan #1, delivered)", "list_when_wpt_dist_m": 100.0, "num_legs_to_run": -2, "plan_id": 1, "sent_by": "sent by GENIoS (plan #1, delivered)", "source": "genios", "surfacing_id": 1, "waypoints": [[31.377238333333334, -80.80228333333334], [31.415829999999996, -80.77439], [31.358366666666665, -80.66999000000001], [31.365348333333333, -80.70161666666667], [31.396275, -80.64545], [31.341001666666664, -80.54923000000001]]}, "now": {"file": "goto_l10.ma", "index": 0, "line": "GENIoS plan #2: 6 waypoints, heading for #0 (31.4287 N 80.7834 W); sent by GENIoS (plan #2, delivered)", "list_when_wpt_dist_m": 100.0, "num_legs_to_run": -2, "plan_id": 2, "sent_by": "sent by GENIoS (plan #2, delivered)", "source": "genios", "surfacing_id": 2, "waypoints": [[31.428743333333333, -80.78339333333334], [31.374871666666664, -80.67816166666667], [31.376281666666667, -80.713085], [31.410446666666665, -80.662385], [31.356336666666667, -80.56243833333333], [31.361338333333332, -80.59381166666667]]}}');
INSERT INTO "glider_state" VALUES('usf-sam','prediction','{"current_mps": [0.1057, 0.0816], "flying": {"file": "goto_l10.ma", "index": 0, "line": "GENIoS plan #2: 6 waypoints, heading for #0 (31.4287 N 80.7834 W); sent by GENIoS (plan #2, delivered)", "list_when_wpt_dist_m": 100.0, "num_legs_to_run": -2, "plan_id": 2, "sent_by": "sent by GENIoS (plan #2, delivered)", "source": "genios", "surfacing_id": 2, "waypoints": [[31.428743333333333, -80.78339333333334], [31.374871666666664, -80.67816166666667], [31.376281666666667, -80.713085], [31.410446666666665, -80.662385], [31.356336666666667, -80.56243833333333], [31.361338333333332, -80.59381166666667]]}, "heading_bias_deg": 0.0, "key": "44c0efbcdba1af11159951fc769e5a1578d84f285def4ae5cd3ffa0d5a489997", "naive": {"surfacing": [1678435839.8, 31.4204613, -80.8118524], "track": [[1678420719.8, 31.4095, -80.8456833, 0.0, 0.0], [1678421319.8, 31.4103509, -80.8459548, 0.0, 0.0], [1678421919.8, 31.4108524, -80.8448706, 128.7, -38.8], [1678422519.8, 31.4112666, -80.8434474, 289.5, -87.4], [1678423119.8, 31.4116808, -80.8420242, 450.3, -136.0], [1678423719.8, 31.4120949, -80.840601, 611.1, -184.5], [1678424319.8, 31.4125091, -80.8391778, 772.0, -233.1], [1678424919.8, 31.4129233, -80.8377546, 932.8, -281.7], [1678425519.8, 31.4133375, -80.8363314, 1093.6, -330.2], [1678426119.8, 31.4137516, -80.8349082, 1254.5, -378.8], [1678426719.8, 31.4141658, -80.833485, 1415.3, -427.3], [1678427319.8, 31.41458, -80.8320618, 1576.1, -475.9], [1678427919.8, 31.4149942, -80.8306386, 1736.9, -524.5], [1678428519.8, 31.4154083, -80.8292154, 1897.8, -573.0], [1678429119.8, 31.4158225, -80.8277922, 2058.6, -621.6], [1678429719.8, 31.4162367, -80.826369, 2219.4, -670.2], [1678430319.8, 31.4166509, -80.8249458, 2380.3, -718.7], [1678430919.8, 31.417065, -80.8235226, 2541.1, -767.3], [1678431519.8, 31.4174792, -80.8220994, 2701.9, -815.8], [1678432119.8, 31.4178934, -80.8206762, 2862.7, -864.4], [1678432719.8, 31.4183076, -80.819253, 3023.6, -913.0], [1678433319.8, 31.4187217, -80.8178298, 3184.4, -961.5], [1678433919.8, 31.4191359, -80.8164066, 3345.2, -1010.1], [1678434519.8, 31.4195501, -80.8149834, 3506.1, -1058.6], [1678435119.8, 31.4199643, -80.8135602, 3666.9, -1107.2], [1678435719.8, 31.4203784, -80.812137, 3827.7, -1155.8], [1678436319.8, 31.4207926, -80.8107138, 3988.5, -1204.3], [1678436919.8, 31.4212068, -80.8092906, 4149.4, -1252.9], [1678437519.8, 31.421621, -80.8078674, 4310.2, -1301.5], [1678438119.8, 31.4220351, -80.8064442, 4471.0, -1350.0], [1678438719.8, 31.4224493, -80.805021, 4631.9, -1398.6], [1678439319.8, 31.4228635, -80.8035978, 4792.7, -1447.1], [1678439919.8, 31.4232777, -80.8021746, 4953.5, -1495.7], [1678440519.8, 31.4236918, -80.8007514, 5114.3, -1544.3], [1678441119.8, 31.424106, -80.7993282, 5275.2, -1592.8], [1678441719.8, 31.4245202, -80.797905, 5436.0, -1641.4], [1678442319.8, 31.4249344, -80.7964818, 5596.8, -1689.9], [1678442919.8, 31.4253485, -80.7950586, 5757.7, -1738.5], [1678443519.8, 31.4257627, -80.7936354, 5918.5, -1787.1], [1678444119.8, 31.4261769, -80.7922122, 6079.3, -1835.6], [1678444479.8, 31.4264254, -80.7913583, 6175.8, -1864.8]]}, "plan_id": 2, "speed_mps": 0.28, "surface_s": 720.0, "surfacing": [1678435839.8, 31.4001318, -80.7810475], "surfacing_id": 2, "track": [[1678420719.8, 31.4095, -80.8456833, 0.0, 0.0], [1678421319.8, 31.4099151, -80.8449789, 0.0, 0.0], [1678421919.8, 31.4099489, -80.8428437, 129.3, -36.8], [1678422519.8, 31.4098502, -80.8402997, 290.8, -82.9], [1678423119.8, 31.4097031, -80.8376943, 452.4, -128.9], [1678423719.8, 31.40951, -80.8350384, 613.9, -175.0], [1678424319.8, 31.4092712, -80.8323321, 775.5, -221.0], [1678424919.8, 31.408989, -80.8295835, 937.1, -267.1], [1678425519.8, 31.4086677, -80.8268054, 1098.6, -313.2], [1678426119.8, 31.4083073, -80.823998, 1260.2, -359.2], [1678426719.8, 31.4079113, -80.82117, 1421.8, -405.3], [1678427319.8, 31.4074851, -80.8183352, 1583.3, -451.3], [1678427919.8, 31.4070291, -80.8154938, 1744.9, -497.4], [1678428519.8, 31.4065472, -80.8126546, 1906.5, -543.4], [1678429119.8, 31.406046, -80.8098316, 2068.0, -589.5], [1678429719.8, 31.4055257, -80.8070251, 2229.6, -635.5], [1678430319.8, 31.4049908, -80.8042431, 2391.2, -681.6], [1678430919.8, 31.4044485, -80.8014992, 2552.7, -727.6], [1678431519.8, 31.4038989, -80.7987933, 2714.3, -773.7], [1678432119.8, 31.4033467, -80.7961327, 2875.9, -819.7], [1678432719.8, 31.4027991, -80.7935294, 3037.4, -865.8], [1678433319.8, 31.4022564, -80.7909832, 3199.0, -911.8], [1678433919.8, 31.4017229, -80.7885, 3360.6, -957.9], [1678434519.8, 31.4012058, -80.7860893, 3522.1, -1003.9], [1678435119.8, 31.4007051, -80.7837513, 3683.7, -1050.0], [1678435719.8, 31.4002247, -80.7814898, 3845.2, -1096.0], [1678436319.8, 31.3997711, -80.7793116, 4006.8, -1142.1], [1678436919.8, 31.3993443, -80.7772167, 4168.4, -1188.1], [1678437519.8, 31.3989475, -80.7752071, 4329.9, -1234.2], [1678438119.8, 31.398586, -80.7732863, 4491.5, -1280.2], [1678438719.8, 31.3982599, -80.7714543, 4653.1, -1326.3], [1678439319.8, 31.3979714, -80.7697109, 4814.6, -1372.3], [1678439919.8, 31.3977245, -80.7680562, 4976.2, -1418.4], [1678440519.8, 31.3975192, -80.7664902, 5137.8, -1464.4], [1678441119.8, 31.3973567, -80.7650107, 5299.3, -1510.5], [1678441719.8, 31.3972393, -80.7636144, 5460.9, -1556.5], [1678442319.8, 31.397167, -80.7623011, 5622.5, -1602.6], [1678442919.8, 31.3971399, -80.7610669, 5784.0, -1648.6], [1678443519.8, 31.3971585, -80.7599051, 5945.6, -1694.7], [1678444119.8, 31.3972228, -80.7588156, 6107.2, -1740.7], [1678444479.8, 31.397283, -80.7581949, 6204.1, -1768.4]]}');
CREATE TABLE log_files (
    glider TEXT NOT NULL,
    name TEXT NOT NULL,
    identity TEXT NOT NULL,
    size INTEGER NOT NULL,
    complete INTEGER NOT NULL,
    mtime REAL,
    PRIMARY KEY (glider, name)
);
INSERT INTO "log_files" VALUES('usf-sam','usf-sam_20230310T000110_network_net_0.log','65024:2302146',24541,1,1.79806239631286454193e+09);
INSERT INTO "log_files" VALUES('usf-sam','usf-sam_20230310T035919_network_net_0.log','65024:2302041',29414,0,1.79806239718086457255e+09);
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
INSERT INTO "meta" VALUES('schema_version','3');
INSERT INTO "meta" VALUES('journal_id','8eadcea623a2478cb51631acb46d7082');
CREATE TABLE modes (
    glider TEXT PRIMARY KEY,
    mode TEXT NOT NULL,
    changed_at TEXT NOT NULL,
    changed_by TEXT NOT NULL
);
INSERT INTO "modes" VALUES('usf-sam','autonomous','2023-03-10T00:00:00Z','config');
CREATE TABLE outages (
    id INTEGER PRIMARY KEY,
    glider TEXT NOT NULL,
    kind TEXT NOT NULL,
    started_at TEXT NOT NULL,
    ended_at TEXT,
    cycles INTEGER NOT NULL,
    first_error TEXT NOT NULL,
    last_error TEXT NOT NULL
);
CREATE TABLE plans (
    id INTEGER PRIMARY KEY,
    glider TEXT NOT NULL,
    surfacing_id INTEGER NOT NULL REFERENCES surfacings (id),
    created_at TEXT NOT NULL,
    controller TEXT NOT NULL,
    sha256 TEXT NOT NULL,
    goto_text TEXT NOT NULL,
    state TEXT NOT NULL,
    reason TEXT NOT NULL,
    target_index INTEGER NOT NULL,
    predicted_lat REAL,
    predicted_lon REAL,
    predicted_time TEXT,
    details TEXT NOT NULL,
    updated_at TEXT NOT NULL,
    UNIQUE (surfacing_id)
);
INSERT INTO "plans" VALUES(1,'usf-sam',1,'2023-03-10T00:01:10Z','genios','4ad696b5dad3ed7dd96df73808b18476a1937ffb3329bec4b3973f580d32ac02','behavior_name=goto_list
# Written by GENIoS on UTC: 2023-03-10T00:01:10
# GENIoS genios plan for usf-sam, surfacing 2023-03-10T00:00:30Z

<start:b_arg>
	b_arg: num_legs_to_run(nodim) -2
	b_arg: start_when(enum) 0 # BAW_IMMEDIATELY
	b_arg: list_stop_when(enum) 7 # BAW_WHEN_WPT_DIST
	b_arg: initial_wpt(enum) 0
	b_arg: num_waypoints(nodim) 6
	b_arg: list_when_wpt_dist(m) 100
<end:b_arg>
<start:waypoints>
-8048.1370	3122.6343
-8046.4634	3124.9498
-8040.1994	3121.5020
-8042.0970	3121.9209
-8038.7270	3123.7765
-8032.9538	3120.4601
<end:waypoints>
','delivered','the glider took it: archived as 20230310T000900_goto_l10.ma and logged as sent',0,3.13961492552505845306e+01,-8.08386018367830132529e+01,'2023-03-10T04:12:30Z','{"forecast": {"files": ["/tmp/old-engine/state/demo-ocean/fort.64.nc"], "issued": "2023-03-10T00:00:00Z", "source": "ADCIRC fort.64.nc", "valid_from": "2023-03-10T00:00:00Z", "valid_until": "2023-03-21T00:00:00Z"}, "forecast_trust": "trusted", "gliadcirc": {"correction_mps": [0.0, 0.0], "decay_h": 48.0, "dives_not_used": [], "dives_used": 0, "type": "gliadcirc", "window_h": 12.42}, "legs": [{"end": [31.396149255250585, -80.83860183678301], "end_time_s": 1678421550.0, "feasible": true, "heading_deg": 111.63525227875853, "note": "", "start": [31.400608481753295, -80.87131172425617], "start_time_s": 1678407150.0, "target_index": 0, "waypoint": [31.37723898335733, -80.80228402667535]}, {"end": [31.38738566860866, -80.77442824688598], "end_time_s": 1678436670.0, "feasible": true, "heading_deg": 86.46095443086925, "note": "", "start": [31.396011922665547, -80.83771433976163], "start_time_s": 1678422270.0, "target_index": 0, "waypoint": [31.41583019189085, -80.77438949678162]}, {"end": [31.383266368709776, -80.74726777157314], "end_time_s": 1678451790.0, "feasible": true, "heading_deg": 100.03941442403686, "note": "", "start": [31.38689497638621, -80.77409680910043], "start_time_s": 1678437390.0, "target_index": 0, "waypoint": [31.358367422662738, -80.66998994593251]}, {"end": [31.37909380099113, -80.71318491129516], "end_time_s": 1678466910.0, "feasible": true, "heading_deg": 110.2321738028918, "note": "", "start": [31.383905427802812, -80.74846122573629], "start_time_s": 1678452510.0, "target_index": 0, "waypoint": [31.365348585605553, -80.70161661301117]}, {"end": [31.37051430810243, -80.6506945571663], "end_time_s": 1678482030.0, "feasible": true, "heading_deg": 86.67261432140025, "note": "", "start": [31.378906251818783, -80.71226761714276], "start_time_s": 1678467630.0, "target_index": 0, "waypoint": [31.396275532720924, -80.64544963465086]}, {"end": [31.366560450142124, -80.62413228866559], "end_time_s": 1678497150.0, "feasible": true, "heading_deg": 101.10800326936315, "note": "", "start": [31.37009429661232, -80.65048853885673], "start_time_s": 1678482750.0, "target_index": 0, "waypoint": [31.3410015802879, -80.5492296372532]}], "warnings": ["current correction is on but the glider''s current estimate is unknown: assuming it has none for the next dive"], "waypoints": [[31.37723898335733, -80.80228402667535], [31.41583019189085, -80.77438949678162], [31.358367422662738, -80.66998994593251], [31.365348585605553, -80.70161661301117], [31.396275532720924, -80.64544963465086], [31.3410015802879, -80.5492296372532]]}','2023-03-10T00:09:00Z');
INSERT INTO "plans" VALUES(2,'usf-sam',2,'2023-03-10T03:59:20Z','genios','dc94ce0b92dc32bf3ff1e84cde7021c14d29880118a548df9d1ed9121d451f81','behavior_name=goto_list
# Written by GENIoS on UTC: 2023-03-10T03:59:20
# GENIoS genios plan for usf-sam, surfacing 2023-03-10T03:58:39.751400Z

<start:b_arg>
	b_arg: num_legs_to_run(nodim) -2
	b_arg: start_when(enum) 0 # BAW_IMMEDIATELY
	b_arg: list_stop_when(enum) 7 # BAW_WHEN_WPT_DIST
	b_arg: initial_wpt(enum) 0
	b_arg: num_waypoints(nodim) 6
	b_arg: list_when_wpt_dist(m) 100
<end:b_arg>
<start:waypoints>
-8047.0036	3125.7246
-8040.6897	3122.4923
-8042.7851	3122.5769
-8039.7431	3124.6268
-8033.7463	3121.3802
-8035.6287	3121.6803
<end:waypoints>
','delivered','the glider took it: archived as 20230310T040709_goto_l10.ma and logged as sent',0,3.140013214912978512e+01,-8.07810473601169292106e+01,'2023-03-10T08:10:39.751400Z','{"forecast": {"files": ["/tmp/old-engine/state/demo-ocean/fort.64.nc"], "issued": "2023-03-10T00:00:00Z", "source": "ADCIRC fort.64.nc", "valid_from": "2023-03-10T00:00:00Z", "valid_until": "2023-03-21T00:00:00Z"}, "forecast_trust": "trusted", "gliadcirc": {"correction_mps": [0.0099, 0.0851], "decay_h": 48.0, "dives_not_used": [], "dives_used": 1, "last_residual_mps": [0.0099, 0.0851], "m2_amplitude_mps": [0.0, 0.0], "tide_fit_h": 37.26, "type": "gliadcirc", "window_h": 12.42}, "legs": [{"end": [31.400132149129785, -80.78104736011693], "end_time_s": 1678435839.7514, "feasible": true, "heading_deg": 105.90879111915703, "note": "", "start": [31.409992099513786, -80.84482972096316], "start_time_s": 1678421439.7514, "target_index": 0, "waypoint": [31.4287439394803, -80.78339309242129]}, {"end": [31.39593351934931, -80.75390303997882], "end_time_s": 1678450959.7514, "feasible": true, "heading_deg": 114.8364708272082, "note": "", "start": [31.40009417617674, -80.78050628047487], "start_time_s": 1678436559.7514, "target_index": 0, "waypoint": [31.374872473025153, -80.67816248626157]}, {"end": [31.39262917466071, -80.72695908059316], "end_time_s": 1678466079.7514, "feasible": true, "heading_deg": 127.13617733837232, "note": "", "start": [31.397016908869066, -80.75508050088104], "start_time_s": 1678451679.7514, "target_index": 0, "waypoint": [31.37628195240057, -80.71308449562228]}, {"end": [31.38311816829784, -80.66344646370925], "end_time_s": 1678481199.7514, "feasible": true, "heading_deg": 102.20994309668546, "note": "", "start": [31.39293815375403, -80.72607937745272], "start_time_s": 1678466799.7514, "target_index": 0, "waypoint": [31.410446626247655, -80.66238478794716]}, {"end": [31.37888001840516, -80.63667815140641], "end_time_s": 1678496319.7514, "feasible": true, "heading_deg": 112.47981757262525, "note": "", "start": [31.383029411862772, -80.66304984869427], "start_time_s": 1678481919.7514, "target_index": 0, "waypoint": [31.356336379966496, -80.56243908606827]}, {"end": [31.374779656247217, -80.60580010279757], "end_time_s": 1678511439.7514, "feasible": true, "heading_deg": 122.34244354623321, "note": "", "start": [31.37984035577199, -80.63777658464758], "start_time_s": 1678497039.7514, "target_index": 0, "waypoint": [31.361337699355932, -80.59381242000474]}], "warnings": [], "waypoints": [[31.4287439394803, -80.78339309242129], [31.374872473025153, -80.67816248626157], [31.37628195240057, -80.71308449562228], [31.410446626247655, -80.66238478794716], [31.356336379966496, -80.56243908606827], [31.361337699355932, -80.59381242000474]]}','2023-03-10T04:07:10Z');
CREATE TABLE surfacings (
    id INTEGER PRIMARY KEY,
    glider TEXT NOT NULL,
    fix_time TEXT NOT NULL,
    fix_epoch REAL NOT NULL,
    lat REAL NOT NULL,
    lon REAL NOT NULL,
    log_file TEXT NOT NULL,
    recorded_at TEXT NOT NULL,
    predicted_lat REAL,
    predicted_lon REAL,
    predicted_from_plan INTEGER,
    data TEXT NOT NULL,
    rejected TEXT
);
INSERT INTO "surfacings" VALUES(1,'usf-sam','2023-03-10T00:00:30Z',1678406430.0,3.13999499999999969195e+01,-8.08700166666666717639e+01,'usf-sam_20230310T000110_network_net_0.log','2023-03-10T00:01:10Z',NULL,NULL,NULL,'{"abort_history": {"cause": null, "details": null, "mission": null, "segment": null, "time": null, "total": 0}, "because": "mission start [behavior surface_1 start_when = 0.0]", "connection_end": "2023-03-10T00:10:30Z", "connection_start": "2023-03-10T00:01:10Z", "curr_time": "2023-03-10T00:01:10Z", "devices": {"errors": [0, 0, 0], "oddities": [0, 0, 0], "warnings": [0, 0, 0]}, "dialogs": 11, "dr_lat": 31.399949999999997, "dr_lon": -80.87001666666667, "fix_time": "2023-03-10T00:00:30Z", "last_dialog_time": "2023-03-10T00:10:30Z", "lat": 31.399949999999997, "line": 2, "log_file": "usf-sam_20230310T000110_network_net_0.log", "lon": -80.87001666666667, "mission_name": "genios.mi", "mission_num": "usf-sam-2023-069-0-0 (0001.0000)", "mission_time_s": 70.0, "sensors": {"c_wpt_lat": {"age_s": 90.0, "unit": "lat", "value": 31.377238333333334}, "c_wpt_lon": {"age_s": 90.0, "unit": "lon", "value": -80.80228333333334}, "m_avg_speed": {"age_s": 612.3, "unit": "m/s", "value": 0.276265632905019}, "m_battery": {"age_s": 2.0, "unit": "volts", "value": 14.9801512692273}, "m_coulomb_amphr_total": {"age_s": 3.852, "unit": "amp-hrs", "value": 12.105}, "m_iridium_signal_strength": {"age_s": 564.1, "unit": "nodim", "value": 4.0}, "m_leakdetect_voltage": {"age_s": 8.0, "unit": "volts", "value": 2.49996947496948}, "m_lithium_battery_relative_charge": {"age_s": 3.886, "unit": "%", "value": 98.4865384615385}, "m_tot_num_inflections": {"age_s": 630.0, "unit": "nodim", "value": 0.0}, "m_vacuum": {"age_s": 18.0, "unit": "inHg", "value": 8.00426435430262}, "u_use_current_correction": {"age_s": null, "unit": "nodim", "value": 1.0}}, "vehicle": "usf-sam", "waypoint": {"age": "0:01h:m", "bearing_deg": 111.0, "lat": 31.377238333333334, "lon": -80.80228333333334, "range_m": 6908.0}}',NULL);
INSERT INTO "surfacings" VALUES(2,'usf-sam','2023-03-10T03:58:39.751400Z',1678420719.7514,31.4095,-8.08456833333333264608e+01,'usf-sam_20230310T035919_network_net_0.log','2023-03-10T03:59:20Z',3.1396988745691469802e+01,-8.08417738056901242788e+01,1,'{"abort_history": {"cause": null, "details": null, "mission": null, "segment": null, "time": null, "total": 0}, "because": "every 240 minutes [behavior surface_2 start_when = 9.0]", "connection_end": "2023-03-10T04:08:39Z", "connection_start": "2023-03-10T03:59:19Z", "curr_time": "2023-03-10T03:59:19Z", "devices": {"errors": [0, 0, 0], "oddities": [0, 0, 0], "warnings": [0, 0, 0]}, "dialogs": 11, "dr_lat": 31.4095, "dr_lon": -80.84568333333333, "fix_time": "2023-03-10T03:58:39.751400Z", "last_dialog_time": "2023-03-10T04:08:39Z", "lat": 31.4095, "line": 2, "log_file": "usf-sam_20230310T035919_network_net_0.log", "lon": -80.84568333333333, "mission_name": "genios.mi", "mission_num": "usf-sam-2023-069-0-1 (0001.0001)", "mission_time_s": 14359.0, "sensors": {"c_wpt_lat": {"age_s": 89.249, "unit": "lat", "value": 31.428743333333333}, "c_wpt_lon": {"age_s": 89.249, "unit": "lon", "value": -80.78339333333334}, "m_avg_speed": {"age_s": 611.549, "unit": "m/s", "value": 0.237291115927834}, "m_battery": {"age_s": 1.249, "unit": "volts", "value": 14.9808917399723}, "m_coulomb_amphr_total": {"age_s": 3.852, "unit": "amp-hrs", "value": 12.6019375394715}, "m_final_water_vx": {"age_s": 603.249, "unit": "m/s", "value": -0.0429423285310144}, "m_final_water_vy": {"age_s": 603.249, "unit": "m/s", "value": 0.157693006163777}, "m_iridium_signal_strength": {"age_s": 563.349, "unit": "nodim", "value": 5.0}, "m_leakdetect_voltage": {"age_s": 27.249, "unit": "volts", "value": 2.49996947496948}, "m_lithium_battery_relative_charge": {"age_s": 3.886, "unit": "%", "value": 98.4228285205806}, "m_surf_water_vx": {"age_s": 603.249, "unit": "m/s", "value": -0.132175233857114}, "m_surf_water_vy": {"age_s": 603.249, "unit": "m/s", "value": 0.19120045392203}, "m_tot_num_inflections": {"age_s": 629.249, "unit": "nodim", "value": 75.0}, "m_vacuum": {"age_s": 17.249, "unit": "inHg", "value": 8.04904511502792}, "m_water_vx": {"age_s": 603.249, "unit": "m/s", "value": -0.0429423285310144}, "m_water_vy": {"age_s": 603.249, "unit": "m/s", "value": 0.157693006163777}, "u_use_current_correction": {"age_s": null, "unit": "nodim", "value": 1.0}}, "vehicle": "usf-sam", "waypoint": {"age": "0:01h:m", "bearing_deg": 70.0, "lat": 31.428743333333333, "lon": -80.78339333333334, "range_m": 6285.0}}',NULL);
CREATE INDEX surfacings_by_glider ON surfacings (glider, fix_epoch);
CREATE INDEX alerts_by_key ON alerts (glider, key, id);
COMMIT;
