/* main.c: the sph-run command line. */
#include <errno.h>
#include <getopt.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "config.h"
#include "log.h"
#include "output.h"
#include "particles.h"
#include "run.h"
#include "scene.h"
#include "signals.h"

#ifndef SPH_ARCH
#define SPH_ARCH "portable"
#endif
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
	      "                      (without it, such a folder is refused and left untouched,\n"
	      "                      unless it holds a start of this same config that stopped\n"
	      "                      before its first checkpoint: that one starts over);\n"
	      "                      with --restart, discard checkpoints newer than the one given\n"
	      "  --restart FILE      continue the run of checkpoint FILE, in FILE's folder, "
	      "exactly\n"
	      "                      as if it had never stopped; 'latest' takes the newest valid\n"
	      "                      checkpoint of the output folder (--output, or the config's\n"
	      "                      output.dir). Without CONFIG the stored config is used; with\n"
	      "                      one, only time.end, output.*, checkpoint.* and run.* may "
	      "differ\n"
	      "  --threads N         OpenMP threads (default: OMP_NUM_THREADS, else\n"
	      "                      SLURM_CPUS_PER_TASK, else all cores); results are bitwise\n"
	      "                      identical for any N\n"
	      "  --quiet             print only warnings and errors\n"
	      "  --report FILE       write a JSON summary of the run (particle-steps/s, time per\n"
	      "                      phase, peak memory, snapshot MB/s) to FILE when it ends\n"
	      "  --config-reference  print the Markdown reference of every config key\n"
	      "  --help              print this help\n"
	      "  --version           print the version\n"
	      "\n"
	      "Exit codes:\n"
	      "  0  success\n"
	      "  1  internal error (a bug: please report it)\n"
	      "  2  usage, config or checkpoint error: nothing was run or written\n"
	      "  3  I/O error (output folder, HDF5 file, disk full, permissions)\n"
	      "  4  numerical failure (NaN/Inf or a runaway speed or density in the state,\n"
	      "     or a moving block leaving the domain): a final snapshot was written\n"
	      "  5  stopped early with a checkpoint (SIGTERM, SIGINT, SIGUSR1 or\n"
	      "     run.max_wall_time): resubmit with --restart latest (docs/batch.md);\n"
	      "     a second SIGINT exits at once with 130, without a checkpoint\n"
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
		fprintf(stderr,
			"sph-run: error: %s must be a whole number from 1 to 4096, got '%s'\n",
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

/* Bytes per particle: every field of the table whose module is on, the reorder scratch and
 * the cell arrays. */
static size_t main_bytes_per_particle(int dim, unsigned modules)
{
	size_t b = 0, widest = 0;
	for (int i = 0; i < particles_n_fields; i++) {
		const struct particles_field *f = &particles_fields[i];
		const size_t sz = particles_type_size(f->type);
		if (f->module && !(modules & f->module))
			continue;
		b += sz * (size_t)(f->components == 3 ? dim : 1);
		if (sz > widest)
			widest = sz;
	}
	return b + widest + 2 * sizeof(size_t);
}

/* Bytes per particle of a checkpoint file: snapshot fields plus checkpoint fields, vectors
 * stored with 3 components. Writing one holds the in-memory file and its copy at once. */
static size_t main_checkpoint_bytes_per_particle(void)
{
	size_t b = 0;
	for (int i = 0; i < particles_n_fields; i++) {
		const struct particles_field *f = &particles_fields[i];
		const size_t sz = particles_type_size(f->type) * (size_t)f->components;
		if (f->flags & PARTICLES_OUTPUT)
			b += sz;
		if (f->flags & PARTICLES_CHECKPOINT)
			b += sz;
	}
	return b;
}

static int main_check(const struct config *cfg)
{
	char *yaml = config_resolved_yaml(cfg);
	fputs(yaml, stdout);
	free(yaml);
	size_t nf, ns;
	const size_t n = scene_count(cfg, &nf, &ns);
	const size_t bpp = main_bytes_per_particle(cfg->dimension, particles_modules(cfg));
	const double h = cfg->support_factor * cfg->spacing;
	size_t cells = 1;
	for (int d = 0; d < cfg->dimension; d++) {
		size_t c = (size_t)((cfg->domain_max[d] - cfg->domain_min[d]) /
				    (h * (1.0 + cfg->verlet_skin)));
		cells *= c ? c : 1;
	}
	/* Verlet lists: an offset and a length per particle, and per fluid particle the
	 * particles within h (1 + skin) of a lattice of the spacing, 4 bytes each, with
	 * verlet.c's 1/4 of room (wall particles near fluid have lists too: in the 3D dam break
	 * half as many again) */
	double lists = 0.0;
	if (cfg->verlet_skin > 0.0) {
		const double q = (1.0 + cfg->verlet_skin) * cfg->support_factor, pi = 3.14159265;
		const double per = cfg->dimension == 3 ? 4.0 / 3.0 * pi * q * q * q : pi * q * q;
		lists = (double)n * (sizeof(size_t) + sizeof(uint32_t)) +
			(double)nf * per * 4.0 * 1.25 * 1.5;
	}
	const double mib =
		((double)n * (double)bpp + (double)cells * sizeof(size_t) + lists) / 1048576.0;
	char lists_text[64] = "";
	if (lists > 0.0)
		snprintf(lists_text, sizeof lists_text, ", and %.1f MiB of Verlet lists",
			 lists / 1048576.0);
	/* While a checkpoint is written: the writer's fixed buffers (it streams the file to
	 * disk, output_write_memory) and about 16 MiB of libraries. Checked against the 3D dam
	 * break: 35.1 MiB estimated, 27.0 MiB peak RSS measured (--report). */
	const size_t cpp = main_checkpoint_bytes_per_particle();
	const double peak = mib + 16.0 + (double)output_write_memory() / 1048576.0;
	printf("# config OK: %s\n# particles: %zu fluid + %zu solid = %zu\n"
	       "# cells: %zu, kernel support h = %g m\n"
	       "# memory estimate: %.1f MiB (%zu bytes per particle%s); %.1f MiB peak while a "
	       "checkpoint is written (%.1f MiB file)\n",
	       cfg->path, nf, ns, n, cells, h, mib, bpp, lists_text, peak,
	       (double)n * (double)cpp / 1048576.0);
	if (cfg->n_gauges > 0) {
		int heights = 0;
		for (int i = 0; i < cfg->n_gauges; i++)
			heights += cfg->gauges[i].type == CONFIG_GAUGE_HEIGHT;
		printf("# gauges: %d pressure, %d height, into gauges.csv every %g s\n",
		       cfg->n_gauges - heights, heights, cfg->gauges_interval);
	}
	return SPH_EXIT_OK;
}

/* Run `r` (fresh or restarted), write the report, free it; returns the exit code. */
static int main_execute(struct run *r, int restarted, int overwrite, const char *report)
{
	int rc = restarted ? run_resume(r, overwrite) : run_simulate(r, overwrite);
	if (report && rc != SPH_EXIT_USAGE && run_report_json(r, report) && rc == SPH_EXIT_OK)
		rc = SPH_EXIT_IO;
	run_free(r);
	free(r);
	return rc;
}

/* The folder holding `path` (".": a bare file name). */
static void main_dirname(const char *path, char *dir, size_t size)
{
	snprintf(dir, size, "%s", path);
	char *slash = strrchr(dir, '/');
	if (!slash)
		snprintf(dir, size, ".");
	else if (slash == dir)
		dir[1] = '\0';
	else
		*slash = '\0';
}

/* Whether two paths name the same existing directory. */
static int main_same_dir(const char *a, const char *b)
{
	struct stat sa, sb;
	return stat(a, &sa) == 0 && stat(b, &sb) == 0 && sa.st_dev == sb.st_dev &&
	       sa.st_ino == sb.st_ino;
}

/* --restart: find the checkpoint, rebuild and check the config, continue the run. */
static int main_restart(const char *which, const char *config_path,
			const struct config_override *over, int n_over, const char *output,
			int threads, int overwrite, int check, const char *report)
{
	int rc = SPH_EXIT_USAGE;
	struct config *given = NULL, *stored = sph_calloc(1, sizeof *stored, "config");
	char *yaml = NULL;
	char path[CONFIG_PATH_LEN + 128], name[CONFIG_PATH_LEN + 160];
	if (config_path) {
		given = sph_calloc(1, sizeof *given, "config");
		if (config_load(given, config_path, over, n_over)) {
			fprintf(stderr, "sph-run: config has errors; nothing was run or written\n");
			goto out;
		}
	}
	if (strcmp(which, "latest") == 0) {
		const char *dir = output ? output : given ? given->output_dir : NULL;
		if (!dir) {
			log_error("--restart latest needs the output folder: --output DIR or a "
				  "config");
			goto out;
		}
		if (output_checkpoint_latest(dir, path, sizeof path))
			goto out;
	} else {
		snprintf(path, sizeof path, "%s", which);
	}
	if (output_checkpoint_config(path, &yaml))
		goto out;
	snprintf(name, sizeof name, "%s:/Config", path);
	/* Its warnings are printed when it is the config that runs (no CONFIG, no --set). */
	const int runs_stored = !config_path && n_over == 0;
	if (runs_stored ? config_load_string(stored, name, yaml, NULL, 0)
			: config_load_string_quiet(stored, name, yaml)) {
		log_error("%s: the stored config does not load", path);
		goto out;
	}
	if (!given && n_over > 0) {
		given = sph_calloc(1, sizeof *given, "config");
		if (config_load_string(given, name, yaml, over, n_over))
			goto out;
	}
	if (given) {
		char keys[32][128];
		const int n = config_diff(stored, given, 1, keys, 32);
		if (n > 0) {
			log_error("%s: the config differs from the checkpoint's in %d key%s that "
				  "cannot change on restart:",
				  path, n, n == 1 ? "" : "s");
			for (int i = 0; i < n && i < 32; i++)
				fprintf(stderr, "    %s\n", keys[i]);
			fprintf(stderr, "  only time.end, output.*, checkpoint.* and run.* may "
					"differ (docs/batch.md)\n");
			goto out;
		}
	}
	struct config *cfg = given ? given : stored;
	/* A restart continues in the checkpoint's folder. */
	char dir[sizeof path];
	main_dirname(path, dir, sizeof dir);
	const char *asked = output ? output : given ? given->output_dir : NULL;
	if (asked && !main_same_dir(asked, dir)) {
		log_error("%s: a restart continues in the checkpoint's folder %s, not %s", path,
			  dir, asked);
		goto out;
	}
	if (strlen(dir) >= sizeof cfg->output_dir) {
		log_error("%s: folder name too long", path);
		goto out;
	}
	memcpy(cfg->output_dir, dir, strlen(dir) + 1);
	if (check) {
		rc = main_check(cfg);
		goto out;
	}
	omp_set_num_threads(threads);
	struct run *r = sph_calloc(1, sizeof *r, "run");
	if (run_init_restart(r, cfg, threads, path)) {
		free(r);
		goto out;
	}
	rc = main_execute(r, 1, overwrite, report);
out:
	free(yaml);
	free(given);
	free(stored);
	return rc;
}

int main(int argc, char **argv)
{
	enum {
		OPT_SET = 256,
		OPT_CHECK,
		OPT_OUTPUT,
		OPT_OVERWRITE,
		OPT_THREADS,
		OPT_QUIET,
		OPT_REPORT,
		OPT_RESTART,
		OPT_REFERENCE,
		OPT_HELP,
		OPT_VERSION
	};
	static const struct option opts[] = {
		{ "set", required_argument, NULL, OPT_SET },
		{ "check", no_argument, NULL, OPT_CHECK },
		{ "output", required_argument, NULL, OPT_OUTPUT },
		{ "overwrite", no_argument, NULL, OPT_OVERWRITE },
		{ "threads", required_argument, NULL, OPT_THREADS },
		{ "quiet", no_argument, NULL, OPT_QUIET },
		{ "report", required_argument, NULL, OPT_REPORT },
		{ "restart", required_argument, NULL, OPT_RESTART },
		{ "config-reference", no_argument, NULL, OPT_REFERENCE },
		{ "help", no_argument, NULL, OPT_HELP },
		{ "version", no_argument, NULL, OPT_VERSION },
		{ NULL, 0, NULL, 0 },
	};
	/* First of all: a batch queue's signal that arrives while the scene is built or a
	 * checkpoint read (minutes, for a large run) must not kill the process. It is honoured
	 * after the first step. */
	signals_install();
	struct config_override *over = sph_calloc((size_t)argc, sizeof *over, "overrides");
	int n_over = 0, check = 0, overwrite = 0, threads = 0;
	const char *output = NULL, *report = NULL, *restart = NULL;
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
		case OPT_RESTART:
			restart = optarg;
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
			printf("sph-run %s (arch %s)\n", SPH_VERSION, SPH_ARCH);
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
	if (restart && optind >= argc - 1) {
		if (!threads)
			threads = main_default_threads();
		const int rc = main_restart(restart, optind < argc ? argv[optind] : NULL, over,
					    n_over, output, threads, overwrite, check, report);
		free(over);
		return rc;
	}
	if (optind != argc - 1) {
		fprintf(stderr, "sph-run: error: %s\n",
			optind >= argc ? "no config file given"
				       : "more than one config file given");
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
	size_t n_fluid = 0;
	scene_count(cfg, &n_fluid, NULL);
	if (n_fluid == 0) {
		fprintf(stderr,
			"%s: error: the blocks hold no fluid particle (every fluid lattice point "
			"lies in an earlier block, or between lattice points)\n",
			cfg->path);
		free(cfg);
		return SPH_EXIT_USAGE;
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
	return main_execute(r, 0, overwrite, report);
}
