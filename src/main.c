/* main.c: the sph-run command line. */
#include <errno.h>
#include <getopt.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config.h"
#include "log.h"
#include "particles.h"
#include "run.h"
#include "scene.h"

#ifndef SPH_VERSION
#define SPH_VERSION "unknown"
#endif

static void main_usage(FILE *f)
{
	fputs("Usage: sph-run [options] CONFIG.yaml\n"
	      "Smoothed Particle Hydrodynamics batch simulator (Müller et al. 2003, Monaghan "
	      "1992).\n"
	      "\n"
	      "Options:\n"
	      "  --set KEY=VALUE     override a config key (repeatable), e.g. --set time.end=0.5,\n"
	      "                      --set domain.max=[4,3], --set blocks.0.radius=0.2;\n"
	      "                      validated exactly like the file\n"
	      "  --check             validate the config, print the resolved config and an\n"
	      "                      estimate of particle count and memory; run nothing\n"
	      "  --output DIR        write output to DIR (overrides output.dir)\n"
	      "  --overwrite         replace the output of an earlier run in the output folder\n"
	      "                      (without it, such a folder is refused and left untouched)\n"
	      "  --threads N         OpenMP threads (default: OMP_NUM_THREADS, else\n"
	      "                      SLURM_CPUS_PER_TASK, else all cores); results are bitwise\n"
	      "                      identical for any N\n"
	      "  --quiet             print only warnings and errors\n"
	      "  --report FILE       write a JSON summary of the run (particle-steps/s, time per\n"
	      "                      phase, peak memory) to FILE when it ends\n"
	      "  --config-reference  print the Markdown reference of every config key\n"
	      "  --help              print this help\n"
	      "  --version           print the version\n"
	      "\n"
	      "Exit codes:\n"
	      "  0  success\n"
	      "  1  internal error (a bug: please report it)\n"
	      "  2  usage or config error: nothing was run or written\n"
	      "  3  I/O error (output folder, HDF5 file, disk full, permissions)\n"
	      "  4  numerical failure (NaN/Inf in the state): a final snapshot was written\n"
	      "\n"
	      "Config keys: docs/config.md. Output files: docs/output.md. Physics: "
	      "docs/physics.md.\n",
	      f);
}

/* Threads: --threads, else OMP_NUM_THREADS, else SLURM_CPUS_PER_TASK, else all cores. */
static int main_parse_threads(const char *s, const char *what)
{
	char *end;
	errno = 0;
	long v = strtol(s, &end, 10);
	if (errno || end == s || *end || v < 1 || v > 4096) {
		fprintf(stderr, "sph-run: error: %s must be a whole number from 1 to 4096, got '%s'\n",
			what, s);
		exit(SPH_EXIT_USAGE);
	}
	return (int)v;
}

static int main_default_threads(void)
{
	const char *s = getenv("OMP_NUM_THREADS");
	if (s && *s) {
		/* OMP_NUM_THREADS may be a list ("4,2"): the first entry is ours. */
		char buf[32];
		snprintf(buf, sizeof buf, "%s", s);
		buf[strcspn(buf, ",")] = '\0';
		return main_parse_threads(buf, "OMP_NUM_THREADS");
	}
	s = getenv("SLURM_CPUS_PER_TASK");
	if (s && *s)
		return main_parse_threads(s, "SLURM_CPUS_PER_TASK");
	return omp_get_num_procs();
}

/* Bytes per particle: every field of the table, the reorder scratch and the cell arrays. */
static size_t main_bytes_per_particle(int dim)
{
	size_t b = 0, widest = 0;
	for (int i = 0; i < particles_n_fields; i++) {
		const struct particles_field *f = &particles_fields[i];
		const size_t sz = particles_type_size(f->type);
		b += sz * (size_t)(f->components == 3 ? dim : 1);
		if (sz > widest)
			widest = sz;
	}
	return b + widest + 2 * sizeof(size_t);
}

static int main_check(const struct config *cfg)
{
	char *yaml = config_resolved_yaml(cfg);
	fputs(yaml, stdout);
	free(yaml);
	size_t nf, ns;
	const size_t n = scene_count(cfg, &nf, &ns);
	const size_t bpp = main_bytes_per_particle(cfg->dimension);
	const double h = cfg->support_factor * cfg->spacing;
	size_t cells = 1;
	for (int d = 0; d < cfg->dimension; d++) {
		size_t c = (size_t)((cfg->domain_max[d] - cfg->domain_min[d]) / h);
		cells *= c ? c : 1;
	}
	const double mib = ((double)n * (double)bpp + (double)cells * sizeof(size_t)) / 1048576.0;
	printf("# config OK: %s\n# particles: %zu fluid + %zu solid = %zu\n"
	       "# cells: %zu, kernel support h = %g m\n"
	       "# memory estimate: %.1f MiB (%zu bytes per particle)\n",
	       cfg->path, nf, ns, n, cells, h, mib, bpp);
	return SPH_EXIT_OK;
}

int main(int argc, char **argv)
{
	enum { OPT_SET = 256, OPT_CHECK, OPT_OUTPUT, OPT_OVERWRITE, OPT_THREADS, OPT_QUIET,
	       OPT_REPORT, OPT_REFERENCE, OPT_HELP, OPT_VERSION };
	static const struct option opts[] = {
		{ "set", required_argument, NULL, OPT_SET },
		{ "check", no_argument, NULL, OPT_CHECK },
		{ "output", required_argument, NULL, OPT_OUTPUT },
		{ "overwrite", no_argument, NULL, OPT_OVERWRITE },
		{ "threads", required_argument, NULL, OPT_THREADS },
		{ "quiet", no_argument, NULL, OPT_QUIET },
		{ "report", required_argument, NULL, OPT_REPORT },
		{ "config-reference", no_argument, NULL, OPT_REFERENCE },
		{ "help", no_argument, NULL, OPT_HELP },
		{ "version", no_argument, NULL, OPT_VERSION },
		{ NULL, 0, NULL, 0 },
	};
	struct config_override *over = sph_calloc((size_t)argc, sizeof *over, "overrides");
	int n_over = 0, check = 0, overwrite = 0, threads = 0;
	const char *output = NULL, *report = NULL;
	opterr = 0;
	int c;
	while ((c = getopt_long(argc, argv, "", opts, NULL)) != -1) {
		switch (c) {
		case OPT_SET:
			over[n_over++].text = optarg;
			break;
		case OPT_CHECK:
			check = 1;
			break;
		case OPT_OUTPUT:
			output = optarg;
			break;
		case OPT_OVERWRITE:
			overwrite = 1;
			break;
		case OPT_THREADS:
			threads = main_parse_threads(optarg, "--threads");
			break;
		case OPT_QUIET:
			log_quiet = 1;
			break;
		case OPT_REPORT:
			report = optarg;
			break;
		case OPT_REFERENCE: {
			char *md = config_reference_markdown();
			fputs(md, stdout);
			free(md);
			free(over);
			return SPH_EXIT_OK;
		}
		case OPT_HELP:
			main_usage(stdout);
			free(over);
			return SPH_EXIT_OK;
		case OPT_VERSION:
			printf("sph-run %s\n", SPH_VERSION);
			free(over);
			return SPH_EXIT_OK;
		default:
			fprintf(stderr, "sph-run: error: unknown or incomplete option '%s'\n",
				argv[optind - 1]);
			fputs("Try 'sph-run --help'.\n", stderr);
			free(over);
			return SPH_EXIT_USAGE;
		}
	}
	if (optind != argc - 1) {
		fprintf(stderr, "sph-run: error: %s\n",
			optind >= argc ? "no config file given" : "more than one config file given");
		fputs("Usage: sph-run [options] CONFIG.yaml (try 'sph-run --help')\n", stderr);
		free(over);
		return SPH_EXIT_USAGE;
	}
	if (!threads)
		threads = main_default_threads();

	struct config *cfg = sph_calloc(1, sizeof *cfg, "config");
	if (config_load(cfg, argv[optind], over, n_over)) {
		fprintf(stderr, "sph-run: config has errors; nothing was run or written\n");
		free(cfg);
		free(over);
		return SPH_EXIT_USAGE;
	}
	free(over);
	if (output) {
		if (strlen(output) >= sizeof cfg->output_dir) {
			fprintf(stderr, "sph-run: error: --output path is too long\n");
			free(cfg);
			return SPH_EXIT_USAGE;
		}
		snprintf(cfg->output_dir, sizeof cfg->output_dir, "%s", output);
	}
	if (check) {
		int rc = main_check(cfg);
		free(cfg);
		return rc;
	}

	omp_set_num_threads(threads);
	struct run *r = sph_calloc(1, sizeof *r, "run");
	run_init(r, cfg, threads);
	free(cfg);
	int rc = run_simulate(r, overwrite);
	if (report && rc != SPH_EXIT_USAGE && run_report_json(r, report) && rc == SPH_EXIT_OK)
		rc = SPH_EXIT_IO;
	run_free(r);
	free(r);
	return rc;
}
