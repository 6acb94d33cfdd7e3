/* output_h5.c: HDF5 helpers of the output module: error messages, types, attributes, groups,
 * and the set of open handles that one call closes. */
#include <stdio.h>
#include <string.h>

#include "log.h"
#include "output_internal.h"

/* ---- open handles, closed at once ----------------------------------------------------------- */

hid_t output_h5_add(struct output_h5_handles *h, hid_t id)
{
	if (id < 0)
		return id;
	SPH_ASSERT(h->n < OUTPUT_H5_MAX_HANDLES);
	h->id[h->n++] = id;
	return id;
}

int output_h5_close_all(struct output_h5_handles *h)
{
	int rc = 0;
	hid_t cause = -1; /* the error stack of the first close that failed */
	while (h->n > 0) {
		const hid_t id = h->id[--h->n];
		herr_t e = -1;
		switch (H5Iget_type(id)) {
		case H5I_FILE:
			e = H5Fclose(id);
			break;
		case H5I_GROUP:
			e = H5Gclose(id);
			break;
		case H5I_DATASET:
			e = H5Dclose(id);
			break;
		case H5I_ATTR:
			e = H5Aclose(id);
			break;
		case H5I_DATASPACE:
			e = H5Sclose(id);
			break;
		case H5I_DATATYPE:
			e = H5Tclose(id);
			break;
		case H5I_GENPROP_LST:
			e = H5Pclose(id);
			break;
		default:
			SPH_ASSERT(!"output_h5_close_all: not a kind of handle it closes");
			break;
		}
		/* The next HDF5 call clears the error stack: keep the first failure's. */
		if (e < 0 && rc == 0) {
			rc = -1;
			cause = H5Eget_current_stack();
		}
	}
	if (cause >= 0)
		H5Eset_current_stack(cause);
	return rc;
}

/* ---- errors, types, attributes, groups ------------------------------------------------------ */

/* HDF5 prints its error stack to stderr by default; we report our own message instead. */
void output_h5_quiet(void)
{
	H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

static herr_t hdf5_innermost(unsigned n, const H5E_error2_t *e, void *data)
{
	if (n == 0 && e->desc && e->desc[0])
		snprintf(data, 512, "%s", e->desc);
	return 0;
}

static inline uint32_t fold16(uint32_t s)
{
	return (s & 0xffff) + (s >> 16);
}

/* Fletcher-32 over 16-bit words taken most significant byte first (an odd last byte as the
 * high half of a word): per word s1 += w, s2 += s1, both sums folded to 17 bits after every
 * 360 words and to 16 at the end, as HDF5's Fletcher-32 filter defines it (its reader checks
 * every chunk against it; test_output_fletcher32_matches_hdf5 compares it with libhdf5's own
 * routine; 4.8-5.5 GB/s against that routine's 1.4 in a microbenchmark, docs/performance.md).
 *
 * Within a block of t words the recurrence sums to s1 += Σ w_k and s2 += t s1 + Σ (t - k) w_k
 * (mod 2^32, as the recurrence's own arithmetic). Four words come from one 64-bit load; the
 * lanes of `even` hold the running sums of words 0 and 2 of each group, those of `odd` words
 * 1 and 3 (32-bit lanes: at most 90 x 65535), and `reven`, `rodd` the sums of those running
 * sums (at most 4095 x 65535 < 2^32, so no lane carries into the next). After m groups,
 * Σ_k (4m - k) w_k = 4 Σ_j R_j - Σ_j j W_j over the word positions j = 0..3. */
uint32_t output_h5_fletcher32(const void *data, size_t len)
{
	const uint64_t lanes = 0x0000ffff0000ffffull;
	const unsigned char *b = data;
	uint32_t s1 = 0, s2 = 0;
	for (size_t words = len / 2; words > 0;) {
		const uint32_t t = words < 360 ? (uint32_t)words : 360, groups = t / 4;
		uint64_t even = 0, odd = 0, reven = 0, rodd = 0;
		for (uint32_t m = 0; m < groups; m++) {
			uint64_t x;
			memcpy(&x, b + 8 * (size_t)m, 8);
#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_BIG_ENDIAN__
			x = __builtin_bswap64(x); /* word 0 in the top 16 bits */
#endif
			even += (x >> 16) & lanes;
			odd += x & lanes;
			reven += even;
			rodd += odd;
		}
		const uint32_t w0 = (uint32_t)(even >> 32), w2 = (uint32_t)even;
		const uint32_t w1 = (uint32_t)(odd >> 32), w3 = (uint32_t)odd;
		const uint32_t r = (uint32_t)(reven >> 32) + (uint32_t)reven +
				   (uint32_t)(rodd >> 32) + (uint32_t)rodd;
		uint32_t sum = w0 + w1 + w2 + w3;
		/* the grouped words' weights t - k are (4 groups - k) + (t - 4 groups) */
		uint32_t weighted = 4 * r - (w1 + 2 * w2 + 3 * w3) + (t - 4 * groups) * sum;
		for (uint32_t k = 4 * groups; k < t; k++) {
			const uint32_t w = (uint32_t)b[2 * k] << 8 | b[2 * k + 1];
			sum += w;
			weighted += (t - k) * w;
		}
		s2 = fold16(s2 + t * s1 + weighted);
		s1 = fold16(s1 + sum);
		b += 2 * (size_t)t;
		words -= t;
	}
	if (len % 2) {
		s1 += (uint32_t)b[0] << 8;
		s2 += s1;
		s1 = fold16(s1);
		s2 = fold16(s2);
	}
	return fold16(s2) << 16 | fold16(s1);
}

/* Log "path:/object: what: cause", the cause being the innermost entry of HDF5's error
 * stack. The next HDF5 call clears that stack, so call this right after the failing one. */
void output_h5_fail(const char *path, hid_t obj, const char *what)
{
	char cause[512] = "unknown HDF5 error";
	H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, hdf5_innermost, cause);
	H5Eclear2(H5E_DEFAULT);
	char where[256] = "";
	if (obj >= 0 && H5Iget_name(obj, where + 1, sizeof where - 1) > 0)
		where[0] = ':';
	log_error("%s%s: %s: %s", path, where, what, cause);
}

/* File and memory types of a field type. */
hid_t output_h5_file_type(enum particles_type t)
{
	switch (t) {
	case PARTICLES_DOUBLE:
		return H5T_IEEE_F64LE;
	case PARTICLES_INT64:
		return H5T_STD_I64LE;
	case PARTICLES_UINT8:
		return H5T_STD_U8LE;
	}
	return -1;
}

hid_t output_h5_mem_type(enum particles_type t)
{
	switch (t) {
	case PARTICLES_DOUBLE:
		return H5T_NATIVE_DOUBLE;
	case PARTICLES_INT64:
		return H5T_NATIVE_INT64;
	case PARTICLES_UINT8:
		return H5T_NATIVE_UINT8;
	}
	return -1;
}

/* A fixed-length string type that holds `len` bytes (HDF5 needs at least one). */
hid_t output_h5_string_type(size_t len)
{
	hid_t t = H5Tcopy(H5T_C_S1);
	if (t < 0)
		return -1;
	if (H5Tset_size(t, len ? len : 1) < 0 || H5Tset_strpad(t, H5T_STR_NULLPAD) < 0 ||
	    H5Tset_cset(t, H5T_CSET_UTF8) < 0) {
		H5Tclose(t);
		return -1;
	}
	return t;
}

/* Attribute `name` on `obj`: a scalar when count is 1, else a 1-D array of `count`. */
int output_h5_attr_write(const char *path, hid_t obj, const char *name, hid_t ftype, hid_t mtype,
			 hsize_t count, const void *value)
{
	char what[128];
	snprintf(what, sizeof what, "cannot write attribute %s", name);
	int rc = 0;
	struct output_h5_handles h = { .n = 0 };
	hid_t a = -1;
	hid_t space = output_h5_add(&h, count == 1 ? H5Screate(H5S_SCALAR)
						   : H5Screate_simple(1, &count, NULL));
	if (space < 0 ||
	    (a = output_h5_add(&h, H5Acreate2(obj, name, ftype, space, H5P_DEFAULT, H5P_DEFAULT))) <
		    0 ||
	    H5Awrite(a, mtype, value) < 0) {
		output_h5_fail(path, obj, what);
		rc = -1;
	}
	if (output_h5_close_all(&h) < 0 && rc == 0) {
		output_h5_fail(path, obj, what);
		rc = -1;
	}
	return rc;
}

/* String attributes are variable-length UTF-8, which h5py reads as str (fixed-length ones
 * come back as bytes). */
int output_h5_attr_string(const char *path, hid_t obj, const char *name, const char *value)
{
	int rc = -1;
	struct output_h5_handles h = { .n = 0 };
	hid_t t = output_h5_add(&h, H5Tcopy(H5T_C_S1));
	if (t < 0 || H5Tset_size(t, H5T_VARIABLE) < 0 || H5Tset_cset(t, H5T_CSET_UTF8) < 0)
		output_h5_fail(path, obj, "cannot make a string type");
	else
		rc = output_h5_attr_write(path, obj, name, t, t, 1, &value);
	output_h5_close_all(&h);
	return rc;
}

hid_t output_h5_group_create(const char *path, hid_t file, const char *name)
{
	/* No modification times in object headers: the same state gives the same bytes. */
	hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
	if (gcpl >= 0)
		H5Pset_obj_track_times(gcpl, 0);
	hid_t g = H5Gcreate2(file, name, H5P_DEFAULT, gcpl >= 0 ? gcpl : H5P_DEFAULT, H5P_DEFAULT);
	if (gcpl >= 0)
		H5Pclose(gcpl);
	if (g < 0) {
		char what[128];
		snprintf(what, sizeof what, "cannot create group %s", name);
		output_h5_fail(path, file, what);
	}
	return g;
}

/* ---- readers -------------------------------------------------------------------------------- */

hid_t output_h5_open_child(const char *path, hid_t parent, const char *name, int dataset)
{
	char what[128];
	htri_t e = H5Lexists(parent, name, H5P_DEFAULT);
	if (e <= 0) {
		snprintf(what, sizeof what, "no %s %s", dataset ? "dataset" : "group", name);
		if (e < 0)
			output_h5_fail(path, parent, what);
		else
			log_error("%s: %s", path, what);
		return -1;
	}
	hid_t id =
		dataset ? H5Dopen2(parent, name, H5P_DEFAULT) : H5Gopen2(parent, name, H5P_DEFAULT);
	if (id < 0) {
		snprintf(what, sizeof what, "cannot open %s", name);
		output_h5_fail(path, parent, what);
	}
	return id;
}

/* Read attribute `name` of `obj`, which must hold exactly `count` values. */
int output_h5_attr_read(const char *path, hid_t obj, const char *name, hid_t mtype, hssize_t count,
			void *value)
{
	char what[128], where[256] = "";
	int rc = -1;
	struct output_h5_handles h = { .n = 0 };
	hid_t a = -1, space = -1;
	/* the group the attribute belongs to (/Header, /Checkpoint), for messages */
	if (H5Iget_name(obj, where, sizeof where) <= 0)
		where[0] = '\0';
	if (H5Aexists(obj, name) <= 0) {
		log_error("%s:%s: no attribute %s", path, where, name);
		return -1;
	}
	snprintf(what, sizeof what, "cannot read attribute %s", name);
	if ((a = output_h5_add(&h, H5Aopen(obj, name, H5P_DEFAULT))) < 0 ||
	    (space = output_h5_add(&h, H5Aget_space(a))) < 0)
		goto out_fail;
	hssize_t n = H5Sget_simple_extent_npoints(space);
	if (n != count) {
		log_error("%s:%s: attribute %s holds %lld values, expected %lld", path, where, name,
			  (long long)n, (long long)count);
		goto out_close;
	}
	if (H5Aread(a, mtype, value) < 0)
		goto out_fail;
	rc = 0;
	goto out_close;

out_fail:
	output_h5_fail(path, obj, what);
out_close:
	output_h5_close_all(&h);
	return rc;
}
