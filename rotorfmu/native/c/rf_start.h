/*
 * rf_start.h: the FMU's own start values, resources/rotorfmu_start_values.json, as the pythonfmu twins
 * read them (rotorfmu/fmu_runtime/slave.py) and `rotorfmu pack` writes them (rotorfmu/cosim/start_values.py):
 * one JSON object {"variable name": value, ...} whose values are numbers (Infinity, -Infinity and NaN as
 * Python writes them) or true/false, each naming a parameter or input of the table.
 */
#ifndef RF_START_H
#define RF_START_H

#include "rf_model.h"

#define RF_START_VALUES_FILE "rotorfmu_start_values.json"
#define RF_GUID_SIZE 40 /* "{8-4-4-4-12}" and its NUL */

/* Read the file under `location` (a file: URI when uri is 1, as FMI 2.0 passes it; a path when 0, as FMI 3.0
   does; NULL, empty, another scheme or no file there: none) into the instance's start values and reset it to
   them. A file that cannot be applied leaves the table's values and the reason in inst->start_error, which
   exitInitializationMode reports. `guid` receives the guid `rotorfmu pack` gives a copy with this file
   (rf_copy_guid), "" if there is none. */
void rf_read_start_values(rf_instance *inst, const char *location, int uri, char guid[RF_GUID_SIZE]);

/* The guid of a copy of the FMU `guid` whose start-values file holds these bytes: two chained 64-bit
   FNV-1a hashes of guid, a NUL and the bytes, as rotorfmu.cosim.start_values.copy_guid computes it. */
void rf_copy_guid(const char *guid, const unsigned char *bytes, size_t size, char out[RF_GUID_SIZE]);

#endif
