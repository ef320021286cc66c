// Fleet schema version 3: a car's login writes only its own vehicles.
//
// Before, fleet_append trusted the `vehicle` each row carries, so one car's
// credentials could write rows that claim another vehicle. Now
// fleet_vehicles maps each login role to the vehicle ids it may write, and
// fleet_append refuses a batch holding any other vehicle.
//
// A login is mapped to a vehicle by its first write (trust on first use, as
// ssh's known_hosts): a vehicle id nobody holds yet is claimed by the first
// login that writes it, and from then on any other login writing it is
// refused. Cars need no step of their own (their vehicle ids are random
// unless set), a fleet of simulated cars sharing one login still works, and
// an upgraded fleet keeps running: rows from before have no writer on record,
// so their vehicles are claimed by the next login that writes them. An
// operator pre-claims or moves a vehicle with one INSERT or UPDATE on
// fleet_vehicles (docs/fleet.md).
//
// The owner and superusers (migrations, operators' tools, bulk loads) are
// not bound and claim nothing.
#include "fleet_schema.hpp"

namespace scadas {

const char* FleetSchemaV3Sql() {
  return R"SQL(
CREATE TABLE fleet_vehicles (
  role_name text NOT NULL, vehicle text NOT NULL,
  claimed_at timestamptz NOT NULL DEFAULT now(),
  PRIMARY KEY (role_name, vehicle));
CREATE INDEX fleet_vehicles_vehicle ON fleet_vehicles (vehicle);
GRANT SELECT ON fleet_vehicles TO scadas_fleet_operator;

-- Cars append only through fleet_append: a plain INSERT would bypass the
-- check below (version 2 let writers insert any row).
REVOKE INSERT ON fleet_scenes, fleet_recommendations, fleet_decisions, fleet_commands
  FROM scadas_fleet_writer;
DROP POLICY car_inserts ON fleet_scenes;
DROP POLICY car_inserts ON fleet_recommendations;
DROP POLICY car_inserts ON fleet_decisions;
DROP POLICY car_inserts ON fleet_commands;

-- Version 2's append becomes the owner's insert; the cars' fleet_append
-- checks the vehicles first, then calls it.
ALTER FUNCTION fleet_append(text, jsonb) RENAME TO fleet_insert_rows;
REVOKE ALL ON FUNCTION fleet_insert_rows(text, jsonb) FROM PUBLIC, scadas_fleet_writer;

-- Raises insufficient_privilege (42501) when `batch` holds a vehicle the
-- calling login (session_user: SECURITY DEFINER changes current_user only)
-- may not write; claims the vehicles nobody holds. Claims take a
-- self-conflicting table lock, so two logins writing a new vehicle at once
-- cannot both claim it; a login's own vehicles need only the key lookup.
CREATE FUNCTION fleet_claim_vehicles(batch jsonb) RETURNS void
LANGUAGE plpgsql SECURITY DEFINER SET search_path = public, pg_temp AS $fn$
DECLARE v text;
BEGIN
  IF pg_has_role(session_user, current_user, 'MEMBER') THEN
    RETURN;  -- the owner or a superuser
  END IF;
  FOR v IN SELECT DISTINCT r.vehicle FROM jsonb_to_recordset(batch) AS r(vehicle text)
           WHERE r.vehicle IS NOT NULL AND NOT EXISTS (
             SELECT FROM fleet_vehicles f
             WHERE f.role_name = session_user AND f.vehicle = r.vehicle) LOOP
    LOCK TABLE fleet_vehicles IN SHARE ROW EXCLUSIVE MODE;
    IF EXISTS (SELECT FROM fleet_vehicles f WHERE f.vehicle = v) THEN
      RAISE EXCEPTION USING ERRCODE = 'insufficient_privilege',
        MESSAGE = format('fleet_append: vehicle %s belongs to another login; the login %s is '
                         'not registered for it, so its rows were refused', v, session_user),
        HINT = 'an operator maps logins to vehicles in fleet_vehicles (docs/fleet.md)';
    END IF;
    INSERT INTO fleet_vehicles (role_name, vehicle) VALUES (session_user, v);
  END LOOP;
END $fn$;
REVOKE ALL ON FUNCTION fleet_claim_vehicles(jsonb) FROM PUBLIC;

CREATE FUNCTION fleet_append(kind text, batch jsonb) RETURNS int
LANGUAGE plpgsql SECURITY DEFINER SET search_path = public, pg_temp AS $fn$
BEGIN
  PERFORM fleet_claim_vehicles(batch);
  RETURN fleet_insert_rows(kind, batch);
END $fn$;
REVOKE ALL ON FUNCTION fleet_append(text, jsonb) FROM PUBLIC;
GRANT EXECUTE ON FUNCTION fleet_append(text, jsonb) TO scadas_fleet_writer;
)SQL";
}

}  // namespace scadas
