// The fleet schema, one SQL script a version (applied in order by
// fleet_schema.cpp, each inside the migration's transaction); version 3 is
// in fleet_schema_v3_sql.cpp.
#include "fleet_schema.hpp"

namespace scadas {
namespace {

// Version 1, the first fleet schema: the four tables keyed by (vehicle, seq),
// decisions without their driver (it was read through the recommendation),
// no row-level security.
constexpr const char* kVersion1 = R"SQL(
CREATE TABLE fleet_scenes (
  vehicle text NOT NULL, seq bigint NOT NULL, local_id bigint NOT NULL, driver text NOT NULL,
  time text, route text, edge text, lane int, pos_m double precision, pos_bucket bigint,
  road_type text, weather text, visibility_m double precision, traffic text, light text,
  received_at timestamptz NOT NULL DEFAULT now(),
  PRIMARY KEY (vehicle, seq));
CREATE TABLE fleet_recommendations (
  vehicle text NOT NULL, seq bigint NOT NULL, local_id bigint NOT NULL, driver text NOT NULL,
  time text, scene_id bigint, edge text, lane int, pos_m double precision, pos_bucket bigint,
  road_type text, weather text, visibility_m double precision, light text,
  function text, arguments jsonb, speed_mph double precision, reason text,
  received_at timestamptz NOT NULL DEFAULT now(),
  PRIMARY KEY (vehicle, seq));
CREATE TABLE fleet_decisions (
  vehicle text NOT NULL, seq bigint NOT NULL, local_id bigint NOT NULL,
  time text, recommendation_id bigint, scene_id bigint, edge text, lane int,
  pos_m double precision, pos_bucket bigint, road_type text, weather text,
  visibility_m double precision, light text, recommended_mph double precision,
  decision text, final_mph double precision,
  received_at timestamptz NOT NULL DEFAULT now(),
  PRIMARY KEY (vehicle, seq));
CREATE TABLE fleet_commands (
  vehicle text NOT NULL, seq bigint NOT NULL, local_id bigint NOT NULL, driver text NOT NULL,
  time text, recommendation_id bigint, function text, arguments jsonb, ok boolean, error text,
  received_at timestamptz NOT NULL DEFAULT now(),
  PRIMARY KEY (vehicle, seq));
CREATE INDEX fleet_decisions_place ON fleet_decisions (edge, pos_bucket, weather, light);
)SQL";

// Version 2: decisions carry their driver; drivers are private (row-level
// security), and the fleet's knowledge leaves only as k-anonymous aggregates.
constexpr const char* kVersion2 = R"SQL(
ALTER TABLE fleet_decisions ADD COLUMN driver text;
UPDATE fleet_decisions d SET driver = r.driver FROM fleet_recommendations r
  WHERE r.vehicle = d.vehicle AND r.local_id = d.recommendation_id;
UPDATE fleet_decisions SET driver = 'default' WHERE driver IS NULL;
ALTER TABLE fleet_decisions ALTER COLUMN driver SET NOT NULL;

-- The place anchor. The lookup is equality on edge (= ANY of the route's
-- edges), pos_bucket, weather and light, which a B-tree answers directly; a
-- range of buckets after an equal edge is a B-tree range scan too. GiST
-- (btree_gist, in postgresql-contrib) earns its keep for overlap, exclusion
-- or mixing with geometry, none of which a bucketed anchor needs, and its
-- index is larger and slower to build and probe. Partial on the counted
-- decisions, covering what the aggregate reads, so it is an index-only scan.
DROP INDEX fleet_decisions_place;
CREATE INDEX fleet_decisions_place ON fleet_decisions (edge, pos_bucket, weather, light)
  INCLUDE (driver, vehicle, time, seq, final_mph)
  WHERE decision IN ('accepted', 'modified') AND final_mph IS NOT NULL;
CREATE INDEX fleet_recommendations_place
  ON fleet_recommendations (edge, pos_bucket, weather, light);

-- Which fleet driver each login role is; a role sees only its own rows.
CREATE TABLE fleet_drivers (role_name text PRIMARY KEY, driver text NOT NULL);
-- The smallest k the aggregate honours, whatever a caller asks for.
CREATE TABLE fleet_settings (min_k int NOT NULL CHECK (min_k >= 2));
INSERT INTO fleet_settings VALUES (5);

DO $$
BEGIN
  IF NOT EXISTS (SELECT FROM pg_roles WHERE rolname = 'scadas_fleet_writer') THEN
    CREATE ROLE scadas_fleet_writer NOLOGIN;    -- cars: insert, never read
  END IF;
  IF NOT EXISTS (SELECT FROM pg_roles WHERE rolname = 'scadas_fleet_driver') THEN
    CREATE ROLE scadas_fleet_driver NOLOGIN;    -- a driver: their own rows
  END IF;
  IF NOT EXISTS (SELECT FROM pg_roles WHERE rolname = 'scadas_fleet_operator') THEN
    CREATE ROLE scadas_fleet_operator NOLOGIN;  -- audits: every row
  END IF;
END $$;

GRANT SELECT ON fleet_schema_version TO scadas_fleet_writer, scadas_fleet_driver,
  scadas_fleet_operator;
GRANT SELECT ON fleet_drivers TO scadas_fleet_driver, scadas_fleet_operator;
ALTER TABLE fleet_drivers ENABLE ROW LEVEL SECURITY;
CREATE POLICY own_mapping ON fleet_drivers FOR SELECT TO scadas_fleet_driver
  USING (role_name = current_user);
CREATE POLICY all_mappings ON fleet_drivers FOR SELECT TO scadas_fleet_operator USING (true);

DO $$
DECLARE t text;
BEGIN
  FOREACH t IN ARRAY ARRAY['fleet_scenes', 'fleet_recommendations', 'fleet_decisions',
                           'fleet_commands'] LOOP
    EXECUTE format('ALTER TABLE %I ENABLE ROW LEVEL SECURITY', t);
    EXECUTE format('GRANT INSERT ON %I TO scadas_fleet_writer', t);
    EXECUTE format('GRANT SELECT ON %I TO scadas_fleet_driver, scadas_fleet_operator', t);
    EXECUTE format('CREATE POLICY car_inserts ON %I FOR INSERT TO scadas_fleet_writer '
                   'WITH CHECK (true)', t);
    EXECUTE format('CREATE POLICY own_rows ON %I FOR SELECT TO scadas_fleet_driver USING '
                   '(driver IN (SELECT f.driver FROM fleet_drivers f '
                   'WHERE f.role_name = current_user))', t);
    EXECUTE format('CREATE POLICY all_rows ON %I FOR SELECT TO scadas_fleet_operator '
                   'USING (true)', t);
  END LOOP;
END $$;

-- Each distinct driver's latest accepted or modified speed per place and
-- conditions: what the aggregate and the operator's audit count. `default`
-- is one driver per vehicle. Owner-only (a view reads past row-level
-- security): drivers get it only through fleet_place_summaries, operators
-- directly.
CREATE VIEW fleet_latest_choices AS
  SELECT DISTINCT ON (d.edge, d.pos_bucket, d.weather, d.light, who.id)
         d.edge, d.pos_bucket, d.weather, d.light, who.id AS who, d.final_mph
  FROM fleet_decisions d
  CROSS JOIN LATERAL (SELECT CASE WHEN d.driver = 'default'
                                  THEN d.vehicle || ':default' ELSE d.driver END AS id) who
  WHERE d.decision IN ('accepted', 'modified') AND d.final_mph IS NOT NULL
  ORDER BY d.edge, d.pos_bucket, d.weather, d.light, who.id, d.time DESC, d.seq DESC;
REVOKE ALL ON fleet_latest_choices FROM PUBLIC;
GRANT SELECT ON fleet_latest_choices TO scadas_fleet_operator;

-- What drivers chose at the places of `edges`: per (edge, pos_bucket,
-- weather, light), the median and quartiles of the latest choices, only
-- where at least k drivers (never fewer than fleet_settings.min_k) are
-- counted, and never who they are. SECURITY DEFINER: it reads as the owner.
CREATE FUNCTION fleet_place_summaries(edges text[], k int DEFAULT 5)
RETURNS TABLE (edge text, pos_bucket bigint, weather text, light text, drivers int,
               median_mph double precision, p25_mph double precision,
               p75_mph double precision)
LANGUAGE sql STABLE SECURITY DEFINER SET search_path = public, pg_temp AS $fn$
  SELECT l.edge, l.pos_bucket, l.weather, l.light, count(*)::int,
         percentile_cont(0.5) WITHIN GROUP (ORDER BY l.final_mph),
         percentile_cont(0.25) WITHIN GROUP (ORDER BY l.final_mph),
         percentile_cont(0.75) WITHIN GROUP (ORDER BY l.final_mph)
  FROM fleet_latest_choices l
  WHERE l.edge = ANY (edges)
  GROUP BY l.edge, l.pos_bucket, l.weather, l.light
  HAVING count(*) >= greatest(k, (SELECT max(min_k) FROM fleet_settings))
$fn$;

-- The car's idempotent append: `batch` is a JSON array of one table's rows
-- (columns by name), each inserted unless its (vehicle, seq) is there. A
-- function because ON CONFLICT needs SELECT on the key, and under row-level
-- security SELECT would need a policy letting a car see rows; as SECURITY
-- DEFINER the car reads nothing. The number of rows it added.
CREATE FUNCTION fleet_append(kind text, batch jsonb) RETURNS int
LANGUAGE plpgsql SECURITY DEFINER SET search_path = public, pg_temp AS $fn$
DECLARE added int;
BEGIN
  IF kind = 'scene' THEN
    INSERT INTO fleet_scenes (vehicle, seq, local_id, driver, time, route, edge, lane, pos_m,
                              pos_bucket, road_type, weather, visibility_m, traffic, light)
    SELECT r.vehicle, r.seq, r.local_id, r.driver, r.time, r.route, r.edge, r.lane, r.pos_m,
           r.pos_bucket, r.road_type, r.weather, r.visibility_m, r.traffic, r.light
    FROM jsonb_to_recordset(batch) AS r(vehicle text, seq bigint, local_id bigint, driver text,
      time text, route text, edge text, lane int, pos_m double precision, pos_bucket bigint,
      road_type text, weather text, visibility_m double precision, traffic text, light text)
    ON CONFLICT (vehicle, seq) DO NOTHING;
  ELSIF kind = 'recommendation' THEN
    INSERT INTO fleet_recommendations (vehicle, seq, local_id, driver, time, scene_id, edge, lane,
      pos_m, pos_bucket, road_type, weather, visibility_m, light, function, arguments, speed_mph,
      reason)
    SELECT r.vehicle, r.seq, r.local_id, r.driver, r.time, r.scene_id, r.edge, r.lane, r.pos_m,
           r.pos_bucket, r.road_type, r.weather, r.visibility_m, r.light, r.function, r.arguments,
           r.speed_mph, r.reason
    FROM jsonb_to_recordset(batch) AS r(vehicle text, seq bigint, local_id bigint, driver text,
      time text, scene_id bigint, edge text, lane int, pos_m double precision, pos_bucket bigint,
      road_type text, weather text, visibility_m double precision, light text, function text,
      arguments jsonb, speed_mph double precision, reason text)
    ON CONFLICT (vehicle, seq) DO NOTHING;
  ELSIF kind = 'decision' THEN
    INSERT INTO fleet_decisions (vehicle, seq, local_id, driver, time, recommendation_id, scene_id,
      edge, lane, pos_m, pos_bucket, road_type, weather, visibility_m, light, recommended_mph,
      decision, final_mph)
    SELECT r.vehicle, r.seq, r.local_id, r.driver, r.time, r.recommendation_id, r.scene_id, r.edge,
           r.lane, r.pos_m, r.pos_bucket, r.road_type, r.weather, r.visibility_m, r.light,
           r.recommended_mph, r.decision, r.final_mph
    FROM jsonb_to_recordset(batch) AS r(vehicle text, seq bigint, local_id bigint, driver text,
      time text, recommendation_id bigint, scene_id bigint, edge text, lane int,
      pos_m double precision, pos_bucket bigint, road_type text, weather text,
      visibility_m double precision, light text, recommended_mph double precision,
      decision text, final_mph double precision)
    ON CONFLICT (vehicle, seq) DO NOTHING;
  ELSIF kind = 'command' THEN
    INSERT INTO fleet_commands (vehicle, seq, local_id, driver, time, recommendation_id, function,
                                arguments, ok, error)
    SELECT r.vehicle, r.seq, r.local_id, r.driver, r.time, r.recommendation_id, r.function,
           r.arguments, r.ok, r.error
    FROM jsonb_to_recordset(batch) AS r(vehicle text, seq bigint, local_id bigint, driver text,
      time text, recommendation_id bigint, function text, arguments jsonb, ok boolean, error text)
    ON CONFLICT (vehicle, seq) DO NOTHING;
  ELSE
    RAISE EXCEPTION 'fleet_append: no table for kind %', kind;
  END IF;
  GET DIAGNOSTICS added = ROW_COUNT;
  RETURN added;
END $fn$;
REVOKE ALL ON FUNCTION fleet_append(text, jsonb) FROM PUBLIC;
GRANT EXECUTE ON FUNCTION fleet_append(text, jsonb) TO scadas_fleet_writer;

REVOKE ALL ON FUNCTION fleet_place_summaries(text[], int) FROM PUBLIC;
GRANT EXECUTE ON FUNCTION fleet_place_summaries(text[], int) TO scadas_fleet_writer,
  scadas_fleet_driver, scadas_fleet_operator;
)SQL";

}  // namespace

const std::vector<const char*>& FleetMigrations() {
  static const std::vector<const char*> kSteps = {kVersion1, kVersion2, FleetSchemaV3Sql()};
  return kSteps;
}

}  // namespace scadas
