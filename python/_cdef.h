/* The part of the eqtune C API the Python binding calls, for cffi (API mode: `...` leaves the
 * layout of each struct and the values of each enum to the C compiler, which reads the real
 * headers; only the fields named here are used from Python). */
typedef int... sig_atomic_t;
void free(void *);

typedef enum { EQTUNE_OK, EQTUNE_EINVAL, EQTUNE_ENOMEM, EQTUNE_EIO, EQTUNE_ENUMERIC,
               EQTUNE_ELAPACK, EQTUNE_EPARSE, EQTUNE_EINFEASIBLE, EQTUNE_EINTERRUPTED,
               ... } eqtune_status;
typedef struct eqtune_error { eqtune_status code; char msg[...]; ...; } eqtune_error;
const char *eqtune_version(void);
const char *eqtune_strerror(eqtune_status code);

/* model */
typedef int... eqtune_quantity;
typedef int... eqtune_mount;
#define EQTUNE_MOUNT_ELASTIC ...
typedef struct { double length_m; double mass_kg; ...; } eqtune_body;
typedef struct { double positions_m[2]; ...; } eqtune_bogies;
typedef int... eqtune_spring_given;
#define EQTUNE_SPRING_BY_STIFFNESS ...
typedef struct { char name[...]; double mass_kg; double position_m; double length_m;
                 eqtune_mount mount; eqtune_spring_given spring; double frequency_Hz;
                 double damping_ratio; ...; } eqtune_equipment;
typedef struct { double frequency_Hz; double stiffness_N_m; double damping_ratio;
                 double damping_Ns_m; ...; } eqtune_mount_values;
eqtune_mount_values eqtune_equipment_mount_values(const eqtune_equipment *unit);
typedef struct { int coherent; double speed_kmh; ...; } eqtune_excitation;
typedef struct { eqtune_body body; eqtune_bogies bogies; size_t equipment_count;
                 const eqtune_equipment *equipment; eqtune_excitation excitation; ...; } eqtune_vehicle;
typedef struct eqtune_model eqtune_model;
typedef struct { char key[...]; char found[...]; char expected[...]; ...; } eqtune_issue;
eqtune_status eqtune_model_create(const eqtune_vehicle *vehicle, eqtune_model **out, eqtune_error *err);
void eqtune_model_destroy(eqtune_model *model);
const eqtune_vehicle *eqtune_model_vehicle(const eqtune_model *model);
const char *eqtune_quantity_name(eqtune_quantity q);
const char *eqtune_quantity_unit(eqtune_quantity q);

/* solver */
typedef struct eqtune_solver eqtune_solver;
eqtune_status eqtune_solver_create(const eqtune_model *model, size_t point_count, const double *x_m,
                                   eqtune_solver **out, eqtune_error *err);
void eqtune_solver_destroy(eqtune_solver *solver);
eqtune_status eqtune_solver_frf(eqtune_solver *solver, double frequency_Hz, eqtune_quantity quantity,
                                double *h_reim, eqtune_error *err);

/* envelope */
typedef int... eqtune_scan;
typedef int... eqtune_peak_pair;
typedef struct { double band_Hz[2]; double step_Hz; double response_step_m; eqtune_quantity quantity;
                 double min_prominence; eqtune_scan scan; eqtune_peak_pair peak_pair; ...; } eqtune_analysis;
typedef struct { double frequency_Hz; double value; double position_m; double prominence; ...; } eqtune_peak;
typedef struct { double envelope_max; double envelope_max_frequency_Hz; double envelope_max_position_m;
                 int has_peak1; int has_peak2; eqtune_peak peak1; eqtune_peak peak2; size_t peak_count;
                 size_t evaluations; ...; } eqtune_objective_result;
typedef struct eqtune_envelope_ws eqtune_envelope_ws;
const char *eqtune_scan_name(eqtune_scan scan);
int eqtune_peak_pair_from_name(const char *name, eqtune_peak_pair *pair);
eqtune_status eqtune_envelope_ws_create(const eqtune_model *model, const eqtune_analysis *analysis,
                                        eqtune_envelope_ws **out, eqtune_error *err);
void eqtune_envelope_ws_destroy(eqtune_envelope_ws *ws);
const double *eqtune_envelope_ws_grid(const eqtune_envelope_ws *ws, size_t *count);
const double *eqtune_envelope_ws_points(const eqtune_envelope_ws *ws, size_t *count);
eqtune_status eqtune_envelope_ws_create_at(const eqtune_model *model, const eqtune_analysis *analysis,
                                           size_t n_points, const double *x_m, eqtune_envelope_ws **out,
                                           eqtune_error *err);
eqtune_status eqtune_envelope_at(eqtune_envelope_ws *ws, size_t n, const double *frequency_Hz,
                                 double *value, double *position_m, eqtune_error *err);
eqtune_status eqtune_objective_eval(eqtune_envelope_ws *ws, eqtune_objective_result *result,
                                    const eqtune_peak **peaks, eqtune_error *err);

/* modes */
typedef int... eqtune_mode_kind;
#define EQTUNE_MODE_BODY_BOUNCE ...
#define EQTUNE_MODE_BODY_PITCH ...
typedef struct { double frequency_Hz; eqtune_mode_kind kind; int order; int unit; double energy_body;
                 double energy_bogie[2]; double *energy_unit; ...; } eqtune_mode_info;
const char *eqtune_mode_kind_name(eqtune_mode_kind kind);
size_t eqtune_mode_named_units(const eqtune_model *model, const eqtune_mode_info *info, size_t *units);
size_t eqtune_mode_label(const eqtune_model *model, const eqtune_mode_info *info, char *buf, size_t size);
eqtune_status eqtune_modes(const eqtune_model *model, size_t count, double max_Hz,
                           double *frequencies_Hz, size_t *found, eqtune_error *err);
eqtune_status eqtune_modes_describe(const eqtune_model *model, size_t count, const double *frequencies_Hz,
                                    eqtune_mode_info *out, double *unit_energy, eqtune_error *err);
typedef struct { double bending_Hz; double modal_mass_kg; double mass_ratio; double frequency_Hz;
                 double damping_ratio; ...; } eqtune_fixed_point;
eqtune_status eqtune_fixed_point_estimate(const eqtune_vehicle *vehicle, size_t unit,
                                          eqtune_fixed_point *out, eqtune_error *err);

/* track, comfort */
typedef int... eqtune_spectrum_kind;
typedef struct { eqtune_spectrum_kind kind; ...; } eqtune_track_spec;
typedef struct eqtune_track eqtune_track;
const char *eqtune_spectrum_name(eqtune_spectrum_kind kind);
eqtune_status eqtune_track_create(const eqtune_track_spec *spec, eqtune_track **out, eqtune_error *err);
void eqtune_track_destroy(eqtune_track *track);
void eqtune_track_support_n_per_m(const eqtune_track *track, double n_lo_hi[2]);
double eqtune_track_psd_cb(const void *user, double n_cycles_per_m);
typedef int... eqtune_comfort_index;
const char *eqtune_comfort_index_name(eqtune_comfort_index index);
typedef struct { size_t speed_count; const double *speeds_kmh; size_t spectrum_break_count;
                 const double *spectrum_breaks_n_per_m; ...; } eqtune_comfort_spec;
size_t eqtune_comfort_points(const eqtune_comfort_spec *spec, const eqtune_vehicle *vehicle,
                             double response_step_m, double *x_m);
size_t eqtune_track_breaks_n_per_m(const eqtune_track *track, size_t cap, double *out);
int eqtune_comfort_check(const eqtune_comfort_spec *spec, const eqtune_excitation *excitation,
                         eqtune_issue *issue);
typedef struct { double value; double position_m; double speed_kmh; ...; } eqtune_comfort_worst;
typedef struct { size_t point_count, speed_count; const double *points_m; const double *speeds_kmh;
                 const double *values; const eqtune_comfort_worst *per_speed;
                 eqtune_comfort_worst worst[...]; size_t unit_count; const double *stroke_rms_m;
                 ...; } eqtune_comfort_result;
typedef struct eqtune_comfort_ws eqtune_comfort_ws;
eqtune_status eqtune_comfort_ws_create(const eqtune_comfort_spec *spec, const eqtune_excitation *excitation,
                                       size_t point_count, const double *x_m,
                                       double (*psd)(const void *, double), const void *psd_user,
                                       const double *support_n_per_m, eqtune_comfort_ws **out,
                                       eqtune_error *err);
void eqtune_comfort_ws_destroy(eqtune_comfort_ws *ws);
void eqtune_comfort_ws_set_strokes(eqtune_comfort_ws *ws, int on);
eqtune_status eqtune_comfort_eval(eqtune_comfort_ws *ws, const eqtune_vehicle *vehicle,
                                  const eqtune_comfort_result **out, eqtune_error *err);
size_t eqtune_response_points(double body_length_m, double response_step_m, double *x_m);

/* objectives */
typedef int... eqtune_objective_kind;
#define EQTUNE_OBJECTIVE_ENVELOPE_MAX ...
#define EQTUNE_OBJECTIVE_PEAK1 ...
#define EQTUNE_OBJECTIVE_PEAK2 ...
#define EQTUNE_OBJECTIVE_WEIGHTED ...
#define EQTUNE_OBJECTIVE_SPERLING_MAX ...
#define EQTUNE_OBJECTIVE_WB_RMS_MAX ...
#define EQTUNE_OBJECTIVE_WK_RMS_MAX ...
#define EQTUNE_NEEDS_COMFORT ...
#define EQTUNE_OBJECTIVE_COUNT ...
typedef struct { eqtune_objective_kind kind; double weights[2]; const eqtune_track_spec *track;
                 const eqtune_comfort_spec *comfort; ...; } eqtune_objective_spec;
typedef struct { eqtune_objective_kind kind; const char *name; const char *description;
                 unsigned needs; ...; } eqtune_objective_kind_info;
const eqtune_objective_kind_info *eqtune_objective_kind_info_of(eqtune_objective_kind kind);
int eqtune_objective_kind_from_name(const char *name, eqtune_objective_kind *kind);
const char *eqtune_objective_kind_name(eqtune_objective_kind kind);
double eqtune_objective_value(const eqtune_objective_spec *spec, const eqtune_objective_result *result);
eqtune_status eqtune_objective_evaluate(const eqtune_vehicle *vehicle, const eqtune_analysis *analysis,
                                        const eqtune_objective_spec *spec, double *value,
                                        eqtune_objective_result *result, eqtune_error *err);

/* optimizer */
typedef int... eqtune_param;
const char *eqtune_param_name(eqtune_param p);
#define EQTUNE_PARAM_FREQUENCY ...
typedef struct { char target[...]; double min, max; ...; } eqtune_variable_spec;
typedef struct eqtune_design eqtune_design;
int eqtune_target_resolve(const eqtune_vehicle *v, const char *target, eqtune_param *param,
                          size_t *units, size_t *unit_count, eqtune_issue *issue);
eqtune_status eqtune_design_create(const eqtune_vehicle *base, size_t variable_count,
                                   const eqtune_variable_spec *variables, eqtune_design **out,
                                   eqtune_error *err);
void eqtune_design_destroy(eqtune_design *d);
size_t eqtune_design_dimension(const eqtune_design *d);
const eqtune_variable_spec *eqtune_design_variable(const eqtune_design *d, size_t i);
const eqtune_vehicle *eqtune_design_base(const eqtune_design *d);
eqtune_param eqtune_design_param(const eqtune_design *d, size_t i);
const size_t *eqtune_design_units(const eqtune_design *d, size_t i, size_t *count);
void eqtune_design_apply(const eqtune_design *d, const double *x, eqtune_vehicle *vehicle,
                         eqtune_equipment *equipment);
typedef struct { double min_gap_m; double balance_tolerance_m; double total_mass_kg;
                 int footprints_on_body; double max_static_deflection_mm; double max_mount_stroke_mm;
                 double min_bending_frequency_Hz; eqtune_objective_spec stroke_settings; ...; }
    eqtune_constraint_spec;
double eqtune_static_deflection_mm(double frequency_Hz);
void eqtune_constraints_prepare(eqtune_constraint_spec *spec, const eqtune_design *d);
eqtune_constraint_spec eqtune_constraint_spec_default(void);
typedef struct { char name[...]; double slack; int equality; double tolerance; char unit[...]; ...; }
    eqtune_constraint_value;
size_t eqtune_constraint_count(const eqtune_constraint_spec *spec, size_t unit_count);
void eqtune_constraints_eval(const eqtune_constraint_spec *spec, const eqtune_vehicle *vehicle,
                             eqtune_constraint_value *values);
int eqtune_constraints_satisfied(size_t n, const eqtune_constraint_value *values);
size_t eqtune_constraints_precheck(const eqtune_constraint_spec *spec, const eqtune_design *d,
                                   char *msg, size_t msg_size);
typedef struct { eqtune_objective_spec objective; eqtune_constraint_spec constraints;
                 char global_algorithm[...]; char local_algorithm[...]; long max_evaluations;
                 double max_time_s; unsigned long seed; size_t alternatives; size_t threads;
                 volatile const sig_atomic_t *stop; ...; } eqtune_optimizer_settings;
int eqtune_algorithm_known(const char *name);
typedef struct { double *x; double value; eqtune_objective_result result; int feasible; ...; }
    eqtune_design_point;
typedef struct { size_t dimension; eqtune_design_point best; eqtune_design_point start;
                 size_t alternative_count; eqtune_design_point *alternatives; size_t constraint_count;
                 eqtune_constraint_value *constraints; size_t evaluations; int interrupted;
                 size_t local_optimum_count; eqtune_design_point *local_optima;
                 char stages[...]; ...; } eqtune_optimizer_outcome;
eqtune_status eqtune_optimize(const eqtune_design *design, const eqtune_analysis *analysis,
                              const eqtune_optimizer_settings *settings,
                              eqtune_optimizer_outcome *outcome, eqtune_error *err);
void eqtune_optimizer_outcome_free(eqtune_optimizer_outcome *outcome);
eqtune_status eqtune_tune_range(const eqtune_design *design, const eqtune_analysis *analysis,
                                const eqtune_objective_spec *objective, const double *x, size_t i,
                                double threshold, volatile const sig_atomic_t *stop, double *low,
                                double *high, eqtune_error *err);
eqtune_status eqtune_tune_range_limited(const eqtune_design *design, const eqtune_analysis *analysis,
                                        const eqtune_objective_spec *objective,
                                        const eqtune_constraint_spec *limits, const double *x, size_t i,
                                        double threshold, volatile const sig_atomic_t *stop, double *low,
                                        double *high, eqtune_error *err);
typedef struct { eqtune_optimizer_settings search; eqtune_objective_kind objectives[2];
                 double reference[2]; ...; } eqtune_pareto_settings;
eqtune_pareto_settings eqtune_pareto_settings_default(void);
typedef struct { double *x; double f[2]; eqtune_objective_result result; ...; } eqtune_pareto_point;
typedef struct { size_t dimension; size_t count; eqtune_pareto_point *points; double reference[2];
                 double hypervolume; size_t evaluations; size_t feasible_evaluations;
                 int interrupted; char stages[...]; ...; } eqtune_pareto_front;
eqtune_status eqtune_pareto_search(const eqtune_design *design, const eqtune_analysis *analysis,
                                   const eqtune_pareto_settings *settings, eqtune_pareto_front *front,
                                   eqtune_error *err);
void eqtune_pareto_front_free(eqtune_pareto_front *front);
size_t eqtune_pareto_knee(size_t count, const double *f, const int *use);
size_t eqtune_pareto_spread(size_t count, const double *f, const int *use, size_t max_shown,
                            int *shown);
void eqtune_pareto_peak_jumps(const eqtune_pareto_front *front, const eqtune_design *design,
                              double band_width_Hz, unsigned check_mask, unsigned *jumps);

/* sweep */
typedef struct { char target[...]; size_t count; double *values; ...; } eqtune_sweep_axis;
eqtune_status eqtune_sweep_axis_parse(const char *text, eqtune_sweep_axis *axis, eqtune_error *err);
void eqtune_sweep_axis_free(eqtune_sweep_axis *axis);
typedef struct { const eqtune_vehicle *vehicle; const eqtune_analysis *analysis;
                 const eqtune_constraint_spec *constraints; size_t axis_count;
                 const eqtune_sweep_axis *axes; size_t at_count; const double *at_m;
                 const eqtune_objective_spec *objective; ...; } eqtune_sweep_spec;
eqtune_sweep_spec eqtune_sweep_spec_default(void);
typedef struct eqtune_sweep eqtune_sweep;
eqtune_status eqtune_sweep_create(const eqtune_sweep_spec *spec, eqtune_sweep **out, eqtune_error *err);
void eqtune_sweep_destroy(eqtune_sweep *sweep);
size_t eqtune_sweep_row_count(const eqtune_sweep *sweep);
typedef struct { size_t index; double values[...]; eqtune_objective_result result; int feasible;
                 double objective; ...; } eqtune_sweep_row;
typedef struct { double max; double frequency_Hz; ...; } eqtune_sweep_at;
int eqtune_sweep_threads(int threads);
eqtune_status eqtune_sweep_eval(const eqtune_sweep *sweep, size_t i0, size_t i1, int threads,
                                eqtune_sweep_row *rows, eqtune_sweep_at *at, eqtune_error *err);

/* robust */
typedef int... eqtune_vehicle_field;
double *eqtune_vehicle_field_of(eqtune_vehicle *v, eqtune_equipment *equipment,
                                eqtune_vehicle_field f, size_t unit);
typedef struct { char key[...]; eqtune_vehicle_field field; size_t unit; size_t draw; ...; }
    eqtune_scatter_param;
typedef struct eqtune_scatter_draw eqtune_scatter_draw;
typedef struct { size_t samples; size_t draw_count; size_t param_count;
                 const eqtune_scatter_param *params; ...; } eqtune_scatter_spec;
typedef struct { char name[...]; ...; } eqtune_statistic;
double eqtune_sample_mean(const double *values, size_t n);
double eqtune_sample_std(const double *values, size_t n, double *scratch);
double eqtune_quantile_sorted(const double *sorted, size_t n, double q);
double eqtune_spearman(const double *a, const double *b, size_t n, double *scratch, size_t *index);
void eqtune_scatter_apply(const eqtune_scatter_spec *s, const double *factors, eqtune_vehicle *v,
                          eqtune_equipment *equipment);
typedef struct { char name[...]; double weight; eqtune_vehicle vehicle; ...; } eqtune_robust_case;
typedef struct { size_t case_count; const eqtune_robust_case *cases; int cases_mean;
                 const eqtune_scatter_spec *scatter; eqtune_statistic statistic;
                 const eqtune_analysis *analysis; const eqtune_objective_spec *objective;
                 long threads; ...; } eqtune_robust_spec;
typedef struct { double nominal[...]; double robust[...]; double *values; ...; }
    eqtune_robust_case_result;
typedef struct { size_t case_count, samples, draw_count; int has_comfort; double *factors;
                 eqtune_robust_case_result *cases; double value; ...; } eqtune_robust_result;
typedef void (*eqtune_design_fn)(void *user, eqtune_vehicle *vehicle, eqtune_equipment *equipment);
eqtune_status eqtune_robust_evaluate(const eqtune_robust_spec *spec, eqtune_design_fn design,
                                     void *user, eqtune_robust_result **out, eqtune_error *err);
void eqtune_robust_result_destroy(eqtune_robust_result *r);

/* config */
typedef struct { int present; char objective[...]; double weights[2]; size_t variable_count;
                 eqtune_variable_spec *variables; double min_gap_m; double balance_tolerance_m;
                 double total_mass_kg; size_t keep_out_count; double (*keep_out_m)[2];
                 char pareto_objectives[2][32]; ...; } eqtune_optimize_spec;
typedef struct { size_t count; char (*entries)[192]; ...; } eqtune_case_sets;
typedef struct eqtune_problem { char path[...]; eqtune_vehicle vehicle; eqtune_analysis analysis;
                 eqtune_optimize_spec optimize; int has_track; eqtune_track_spec track;
                 int has_comfort; eqtune_comfort_spec comfort; size_t case_count;
                 eqtune_robust_case *cases; eqtune_case_sets *case_sets; int cases_mean;
                 int has_scatter; eqtune_scatter_spec scatter; eqtune_statistic statistic;
                 ...; } eqtune_problem;
eqtune_status eqtune_problem_load(const char *path, size_t override_count, const char *const *overrides,
                                  eqtune_problem **out, eqtune_error *err);
void eqtune_problem_destroy(eqtune_problem *problem);
eqtune_status eqtune_problem_optimizer_settings(const eqtune_problem *problem,
                                               eqtune_optimizer_settings *settings, eqtune_error *err);

/* The binding's own helper (build_ffi.py): the complex response at point_count points for
 * each of nf frequencies, point k of frequency i at h[2 (k nf + i)] (the layout of a NumPy
 * complex array of shape (points, frequencies)); one C loop, the GIL released once. */
eqtune_status eqtune_py_frf(eqtune_solver *solver, size_t nf, const double *frequency_Hz,
                            eqtune_quantity quantity, size_t point_count, double *h, eqtune_error *err);
