/*
 * What the generated equations of an exported driveline provide to the FMI
 * functions (drivetrain_fmu.c).  The generated file (<model identifier>_model.c)
 * defines every name below from the model's symbolic equations.
 *
 * Vectors:
 *   x  the continuous states [SI], dtm_n_states of them;
 *   par  the FMU's parameters in value-reference order (dotted names, then
 *        engine.braking_coefficient and v0) [SI];
 *   p  the equations' parameter symbols, p[k] = dtm_symbol_scale[k] *
 *      par[dtm_symbol_source[k]];
 *   u  the throttle input [%];
 *   z  the unknowns of steady motion: the states, then the engine torque [N m].
 */
#ifndef DRIVETRAIN_MODEL_H
#define DRIVETRAIN_MODEL_H

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

extern const char dtm_guid[];
extern const int dtm_n_states;
extern const int dtm_n_outputs;
extern const int dtm_n_parameters;
extern const int dtm_n_symbols;

/* value references: states, derivatives, the input, outputs, parameters, then the
   calculated parameters steady_throttle and steady_engine_torque */
extern const unsigned int dtm_vr_states;
extern const unsigned int dtm_vr_derivatives;
extern const unsigned int dtm_vr_throttle;
extern const unsigned int dtm_vr_outputs;
extern const unsigned int dtm_vr_parameters;
extern const unsigned int dtm_vr_steady_throttle;
extern const unsigned int dtm_vr_steady_torque;
extern const unsigned int dtm_n_reals;

extern const double dtm_parameter_start[];
extern const double dtm_throttle_start;
extern const int dtm_symbol_source[];
extern const double dtm_symbol_scale[];

/* the Dormand-Prince 5(4) pair of the Co-Simulation integrator: stage rows 1 to 6
   (row 6 gives the 5th-order solution) and the error weights */
extern const double dtm_dopri_a[7][6];
extern const double dtm_dopri_e[7];

/* dx/dt with the engine torque of the throttle u (engine braking at u <= 0) */
void dtm_rhs(const double *x, const double *p, double u, double *dx);
/* the outputs in the units of the simulate CSV */
void dtm_outputs(const double *x, const double *p, double u, double *y);
/* steady motion: r = [f(x, T); v(x) - v0] of z = [x; T] */
void dtm_steady_residual(const double *z, const double *p, double *r);
/* its exact Jacobian dr/dz, row-major, (dtm_n_states + 1)^2 entries */
void dtm_steady_jacobian(const double *z, const double *p, double *jac);
/* the fired engine's torque at throttle u (0 to 100 %) and its slope dT/du */
void dtm_map_torque(const double *x, const double *p, double u, double *torque_slope);

#endif
