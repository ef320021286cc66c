// The TraCI protocol ids the client uses, in one constexpr place.
//
// Taken from SUMO's own TraCIConstants.h (Debian's `sumo` package installs it)
// so no id is retyped here; this header only names the subset we speak.
#pragma once

#include <libsumo/TraCIConstants.h>

namespace scadas::sim::traci {

// Commands and their responses.
inline constexpr int kCmdGetVersion = libsumo::CMD_GETVERSION;
inline constexpr int kCmdSimStep = libsumo::CMD_SIMSTEP;
inline constexpr int kCmdClose = libsumo::CMD_CLOSE;
inline constexpr int kCmdGetSimVariable = libsumo::CMD_GET_SIM_VARIABLE;
inline constexpr int kResponseGetSimVariable = libsumo::RESPONSE_GET_SIM_VARIABLE;
inline constexpr int kCmdGetVehicleVariable = libsumo::CMD_GET_VEHICLE_VARIABLE;
inline constexpr int kResponseGetVehicleVariable = libsumo::RESPONSE_GET_VEHICLE_VARIABLE;
inline constexpr int kCmdSetVehicleVariable = libsumo::CMD_SET_VEHICLE_VARIABLE;
inline constexpr int kCmdGetLaneVariable = libsumo::CMD_GET_LANE_VARIABLE;
inline constexpr int kResponseGetLaneVariable = libsumo::RESPONSE_GET_LANE_VARIABLE;

// Variables.
inline constexpr int kIdList = libsumo::TRACI_ID_LIST;
inline constexpr int kTime = libsumo::VAR_TIME;
inline constexpr int kSpeed = libsumo::VAR_SPEED;
inline constexpr int kMaxSpeed = libsumo::VAR_MAXSPEED;
inline constexpr int kPosition = libsumo::VAR_POSITION;
inline constexpr int kAngle = libsumo::VAR_ANGLE;
inline constexpr int kTau = libsumo::VAR_TAU;
inline constexpr int kRoadId = libsumo::VAR_ROAD_ID;
inline constexpr int kLaneId = libsumo::VAR_LANE_ID;
inline constexpr int kLaneIndex = libsumo::VAR_LANE_INDEX;
inline constexpr int kLanePosition = libsumo::VAR_LANEPOSITION;
inline constexpr int kLeader = libsumo::VAR_LEADER;
inline constexpr int kLaneChangeMode = libsumo::VAR_LANECHANGE_MODE;
inline constexpr int kChangeLane = libsumo::CMD_CHANGELANE;
inline constexpr int kSpeedMode = libsumo::VAR_SPEEDSETMODE;
inline constexpr int kTypeId = libsumo::VAR_TYPE;

// Value types.
inline constexpr int kTypePosition2D = libsumo::POSITION_2D;
inline constexpr int kTypeUbyte = libsumo::TYPE_UBYTE;
inline constexpr int kTypeByte = libsumo::TYPE_BYTE;
inline constexpr int kTypeInteger = libsumo::TYPE_INTEGER;
inline constexpr int kTypeDouble = libsumo::TYPE_DOUBLE;
inline constexpr int kTypeString = libsumo::TYPE_STRING;
inline constexpr int kTypeStringList = libsumo::TYPE_STRINGLIST;
inline constexpr int kTypeCompound = libsumo::TYPE_COMPOUND;

// Status results.
inline constexpr int kResultOk = libsumo::RTYPE_OK;
inline constexpr int kResultNotImplemented = libsumo::RTYPE_NOTIMPLEMENTED;
inline constexpr int kResultError = libsumo::RTYPE_ERR;

inline constexpr double kInvalidDouble = libsumo::INVALID_DOUBLE_VALUE;

}  // namespace scadas::sim::traci
