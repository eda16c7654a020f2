/* eqtune: the vehicle model (interface spec section 1).
 *
 * A vehicle is described by plain structs with defaults (eqtune_vehicle_default), then turned
 * into an immutable, validated eqtune_model by eqtune_model_create. A model is read-only after
 * creation, so one model may be shared by any number of threads; each thread uses its own
 * solver workspace (solver.h).
 *
 * Conventions: SI units; harmonic motion z(t) = Re(Z e^{iωt}); x runs from the left end of the
 * body (x = 0) to the right end (x = L); the vehicle runs toward +x.
 */
#ifndef EQTUNE_MODEL_H
#define EQTUNE_MODEL_H

#include <stddef.h>

#include "eqtune/error.h"

#ifdef __cplusplus
extern "C" {
#endif

/* How the body's bending stiffness D(ω) becomes complex. */
typedef enum {
  EQTUNE_DAMPING_LOSS_FACTOR = 0,  /* D = EI (1 + i·value); value: loss factor η (-) */
  EQTUNE_DAMPING_KELVIN_VOIGT = 1, /* D = EI + iω·value; value: μI (N·m²·s) */
  EQTUNE_DAMPING_MODAL_RATIO = 2,  /* D = EI (1 + iω·2·value/(2π·reference_Hz)); value: ζ (-) */
  EQTUNE_DAMPING_COUNT
} eqtune_damping_model;

typedef struct {
  double length_m;              /* L > 0 */
  double mass_kg;               /* whole body mass > 0; ρ = mass_kg / L */
  double bending_stiffness_Nm2; /* EI > 0 */
  eqtune_damping_model damping_model;
  double damping_value;         /* meaning set by damping_model, >= 0 */
  double damping_reference_Hz;  /* modal_ratio only: > 0 */
} eqtune_body;

typedef struct {
  double stiffness_N_m; /* > 0 */
  double damping_Ns_m;  /* >= 0 */
} eqtune_suspension;

typedef struct {
  double positions_m[2];          /* bogie centres on the body, any order, in [0, L] */
  double mass_kg;                 /* each bogie frame, > 0 */
  double wheelset_half_spacing_m; /* wheelsets at p ± this, > 0 */
  eqtune_suspension primary;      /* per wheelset */
  eqtune_suspension secondary;    /* per bogie */
} eqtune_bogies;

typedef enum { EQTUNE_MOUNT_RIGID = 0, EQTUNE_MOUNT_ELASTIC = 1 } eqtune_mount;

#define EQTUNE_NAME_SIZE 64

/* Which number of a pair states an elastic mount: the spring by its frequency on the unit's
 * mass (frequency_Hz) or by its stiffness (stiffness_N_m), the damper by its ratio
 * (damping_ratio) or its coefficient (damping_Ns_m). The stated one is kept when the mass
 * changes; the other follows from k = m (2π f)² and c = 2 ζ √(k m). The zero values (the
 * frequency and the ratio) are the seed paper's form. */
typedef enum { EQTUNE_SPRING_BY_FREQUENCY = 0, EQTUNE_SPRING_BY_STIFFNESS = 1 } eqtune_spring_given;
typedef enum { EQTUNE_DAMPER_BY_RATIO = 0, EQTUNE_DAMPER_BY_COEFFICIENT = 1 } eqtune_damper_given;

typedef struct {
  char name[EQTUNE_NAME_SIZE]; /* unique, non-empty */
  double mass_kg;              /* > 0 */
  double position_m;           /* centre of mass, in [0, L] */
  double length_m;             /* footprint along the body (layout constraints only), >= 0 */
  eqtune_mount mount;
  eqtune_spring_given spring;  /* elastic only: which of frequency_Hz, stiffness_N_m is stated */
  double frequency_Hz;         /* elastic, stated: k = m (2π f)², > 0 */
  double stiffness_N_m;        /* elastic, stated: k > 0 */
  eqtune_damper_given damper;  /* elastic only: which of damping_ratio, damping_Ns_m is stated */
  double damping_ratio;        /* elastic, stated: c = 2 ζ √(k m), >= 0 (dimensionless) */
  double damping_Ns_m;         /* elastic, stated: c >= 0 */
} eqtune_equipment;

/* An elastic mount in both forms, each pair's unstated number derived from the stated one. */
typedef struct {
  double frequency_Hz;
  double stiffness_N_m;
  double damping_ratio;
  double damping_Ns_m;
} eqtune_mount_values;

/* Both forms of the mount of `unit` (elastic; the fields its `spring` and `damper` do not name
 * are not read): f = √(k/m) / 2π or k = m (2π f)², ζ = c / (2 √(k m)) or c = 2 ζ √(k m). A unit
 * whose stated number gives the same k and c as another's gives bit for bit the same values. */
eqtune_mount_values eqtune_equipment_mount_values(const eqtune_equipment *unit);

typedef struct {
  int coherent;     /* nonzero: all wheelsets excited in phase (v → ∞) */
  double speed_kmh; /* used when !coherent: > 0 */
} eqtune_excitation;

typedef enum {
  EQTUNE_QUANTITY_DISPLACEMENT = 0, /* H */
  EQTUNE_QUANTITY_VELOCITY = 1,     /* iω H */
  EQTUNE_QUANTITY_ACCELERATION = 2, /* −ω² H */
  EQTUNE_QUANTITY_COUNT
} eqtune_quantity;

/* At most this many equipment units: the attachment system is dense, (2+n)^3 work per
 * frequency, which at 1000 units is already seconds per frequency (docs/performance.md). */
#define EQTUNE_MAX_UNITS 1000

/* The whole vehicle. `equipment` points to `equipment_count` entries owned by the caller;
 * eqtune_model_create copies them. */
typedef struct {
  eqtune_body body;
  eqtune_bogies bogies;
  size_t equipment_count;
  const eqtune_equipment *equipment;
  eqtune_excitation excitation;
} eqtune_vehicle;

/* Defaults: the Table 2 body and bogies of the seed paper (hysteretic loss factor 0.015),
 * no equipment, coherent excitation. */
eqtune_vehicle eqtune_vehicle_default(void);
/* Defaults for one equipment unit: rigid, 1000 kg at 0 m, no footprint, ζ = 0.06. */
eqtune_equipment eqtune_equipment_default(void);

/* What is wrong with a vehicle (or analysis) definition, in problem-file terms, so that the
 * problem-file reader can point at the line. */
typedef struct {
  char key[128];     /* dotted problem-file path: "body.length_m", "equipment.eq2.frequency_Hz" */
  char found[96];    /* the offending value as text: "-3", "nan", "\"eq1\" twice" */
  char expected[160];/* what would be accepted: "a number > 0 (kg)" */
} eqtune_issue;

/* Fill `issue` (if not NULL) with the three texts, each cut to its field; returns 0 (so that a
 * check can `return eqtune_issue_set(...)` for "invalid"). */
int eqtune_issue_set(eqtune_issue *issue, const char *key, const char *found, const char *expected);

/* Check a vehicle against the physical rules of the interface spec. Returns 1 if valid; else 0
 * and, if `issue` is not NULL, describes the first problem found. */
int eqtune_vehicle_check(const eqtune_vehicle *vehicle, eqtune_issue *issue);

typedef struct eqtune_model eqtune_model;

/* Validate `vehicle` and build an immutable model. On failure *out is untouched and err names
 * the first offending field (e.g. "equipment[2].frequency_Hz: found 0, expected > 0"). */
eqtune_status eqtune_model_create(const eqtune_vehicle *vehicle, eqtune_model **out,
                                  eqtune_error *err);
/* NULL does nothing. */
void eqtune_model_destroy(eqtune_model *model);

/* The vehicle as validated (equipment array borrowed from the model, valid for its lifetime).
 * Its elastic units have all four mount fields filled (eqtune_equipment_mount_values). */
const eqtune_vehicle *eqtune_model_vehicle(const eqtune_model *model);

/* Names of enum values as the problem file spells them; NULL for out-of-range values. */
const char *eqtune_damping_model_name(eqtune_damping_model m);
const char *eqtune_quantity_name(eqtune_quantity q);
const char *eqtune_mount_name(eqtune_mount m);

#ifdef __cplusplus
}
#endif
#endif /* EQTUNE_MODEL_H */
