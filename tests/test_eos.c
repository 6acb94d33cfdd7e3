/* test_eos.c: the equations of state against their formulas (include/eos.h), and the sound
 * speed derived from the expected largest speed. */
#include "test_util.h"

#include <math.h>

#include "eos.h"
#include "run.h"

static struct eos make_eos(int type, double gamma, int clamp, double bg)
{
	struct eos e = { 0 };
	e.type = type;
	e.rho0 = 1000.0;
	e.inv_rho0 = 1e-3;
	e.k = 2500.0;
	e.gamma = gamma;
	e.gamma_is_7 = gamma == 7.0;
	e.b = 1000.0 * 30.0 * 30.0 / gamma;
	e.clamp = clamp;
	e.p_background = bg;
	return e;
}

static void test_eos_formulas(void **s)
{
	(void)s;
	const double rhos[] = { 950.0, 999.0, 1000.0, 1003.0, 1100.0 };
	for (size_t i = 0; i < sizeof rhos / sizeof rhos[0]; i++) {
		const double rho = rhos[i];
		struct eos lin = make_eos(0, 7.0, 0, 0.0);
		assert_true(fabs(eos_pressure(&lin, rho, 0) - 2500.0 * (rho - 1000.0)) < 1e-9);
		for (int g = 0; g < 2; g++) {
			const double gamma = g ? 7.0 : 1.4;
			struct eos t = make_eos(1, gamma, 0, 0.0);
			const double want =
				1000.0 * 900.0 / gamma * (pow(rho / 1000.0, gamma) - 1.0);
			assert_true(fabs(eos_pressure(&t, rho, 0) - want) <= 1e-12 * 9e5);
			/* dp/drho = c^2 */
			const double e = 1e-3;
			const double c2 =
				(eos_pressure(&t, rho + e, 0) - eos_pressure(&t, rho - e, 0)) /
				(2.0 * e);
			assert_true(fabs(c2 - pow(eos_sound_speed(&t, rho), 2)) < 1e-5 * c2);
		}
	}
	struct eos t = make_eos(1, 7.0, 0, 0.0);
	assert_true(fabs(eos_sound_speed(&t, 1000.0) - 30.0) < 1e-12);
}

static void test_eos_clamp_and_background(void **s)
{
	(void)s;
	struct eos free_p = make_eos(1, 7.0, 0, 0.0), clamped = make_eos(1, 7.0, 1, 0.0);
	struct eos bg = make_eos(1, 7.0, 1, 500.0);
	assert_true(eos_pressure(&free_p, 990.0, 0) < 0.0);
	assert_true(eos_pressure(&clamped, 990.0, 0) == 0.0);
	/* walls only push, whatever the clamp setting */
	assert_true(eos_pressure(&free_p, 990.0, 1) == 0.0);
	assert_true(eos_pressure(&bg, 990.0, 0) == 500.0);
	assert_true(eos_pressure(&bg, 1010.0, 0) == eos_pressure(&clamped, 1010.0, 0) + 500.0);
}

/* eos_density inverts eos_pressure (linear, Tait with gamma 7 and 1.4, with and without a
 * background pressure) wherever no clamp acts: rho -> p -> rho to round-off. */
static void test_eos_density_round_trip(void **s)
{
	(void)s;
	const double rhos[] = { 950.0, 999.0, 1000.0, 1003.0, 1100.0 };
	const struct eos es[] = { make_eos(0, 7.0, 0, 0.0), make_eos(0, 7.0, 0, 500.0),
				  make_eos(1, 7.0, 0, 0.0), make_eos(1, 1.4, 0, 0.0),
				  make_eos(1, 7.0, 0, 500.0) };
	for (size_t k = 0; k < sizeof es / sizeof es[0]; k++) {
		for (size_t i = 0; i < sizeof rhos / sizeof rhos[0]; i++) {
			const double p = eos_pressure(&es[k], rhos[i], 0);
			assert_true(fabs(eos_density(&es[k], p) - rhos[i]) <= 1e-12 * rhos[i]);
		}
		/* the background pressure alone is the rest density */
		assert_true(fabs(eos_density(&es[k], es[k].p_background) - 1000.0) < 1e-12);
	}
}

/* physics.eos.sound_speed: 0 derives c0 = 10 max_speed (Monaghan 1994). */
/* eos_energy against an independent quadrature of its definition, u = int_rho0^rho p/r^2 dr
 * (composite Simpson, 2000 panels; rho0 is an end point, so the clamp's kink there is not
 * inside a panel), for every EOS, with and without the clamp and a background pressure. */
static void test_eos_energy_is_the_work_of_compression(void **s)
{
	(void)s;
	const double rhos[] = { 900.0, 990.0, 999.9, 1000.0, 1000.1, 1010.0, 1150.0 };
	for (int type = 0; type < 2; type++)
		for (int g = 0; g < 2; g++)
			for (int clamp = 0; clamp < 2; clamp++)
				for (int bg = 0; bg < 2; bg++) {
					struct eos e = make_eos(type, g ? 7.0 : 1.4, clamp,
								bg ? 500.0 : 0.0);
					for (size_t i = 0; i < sizeof rhos / sizeof rhos[0]; i++) {
						const double rho = rhos[i], n = 2000.0;
						const double w = (rho - 1000.0) / n;
						double sum = 0.0;
						for (int k = 0; k <= (int)n; k++) {
							const double r = 1000.0 + k * w;
							const double f =
								eos_pressure(&e, r, 0) / (r * r);
							sum += (k == 0 || k == (int)n ? 1.0
								: k % 2               ? 4.0
										      : 2.0) *
							       f;
						}
						const double want = sum * w / 3.0;
						const double got = eos_energy(&e, rho, 0);
						assert_true(fabs(got - want) <=
							    1e-9 * fabs(want) + 1e-12);
					}
					assert_true(eos_energy(&e, 1000.0, 0) == 0.0);
					/* a solid is always clamped: no energy below rho0 but the
					 * background's */
					assert_true(fabs(eos_energy(&e, 950.0, 1) -
							 e.p_background * 1e-3 * (-50.0 / 950.0)) <
						    1e-15);
				}
}

static void test_eos_derived_sound_speed(void **s)
{
	(void)s;
	const struct config_override over[] = { { "physics.eos.sound_speed=0" },
						{ "physics.eos.max_speed=4.5" } };
	struct config cfg;
	assert_int_equal(config_load(&cfg, "tests/data/tiny_dam_2d.yaml", over, 2), 0);
	struct run *r = calloc(1, sizeof *r);
	run_init(r, &cfg, 1);
	assert_true(r->k.sound_speed == 45.0);
	assert_true(fabs(r->k.eos.b - 1000.0 * 45.0 * 45.0 / 7.0) < 1e-6);
	run_free(r);
	free(r);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_eos_formulas),
		cmocka_unit_test(test_eos_clamp_and_background),
		cmocka_unit_test(test_eos_density_round_trip),
		cmocka_unit_test(test_eos_energy_is_the_work_of_compression),
		cmocka_unit_test(test_eos_derived_sound_speed),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
