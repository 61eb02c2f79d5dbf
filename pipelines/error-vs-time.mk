# Error against run time of umbra's approximate stages, each a CSV and one log-log plot (error up, time across):
# item-buffer supersampling (k x k and adaptive, against a k = REFERENCE_K reference: the share of pixels whose
# face differs), renderer supersampling (k x k and adaptive, against 32 x 32: the mean absolute error), RPC
# fitting (grid density and height layers, against the exact sensor: the RMS check error in pixels), and the
# iterative inverses against their tolerance: lens undistortion per model (ray error in pixels) and RPC
# localization from the RPC's centre or a start grid (ground error in metres), against converged answers.
#   make -f pipelines/error-vs-time.mk BIN=build OUT=bench-out
include $(dir $(lastword $(MAKEFILE_LIST)))common.mk

BIN ?= build
OUT ?= bench-out
REFERENCE_K ?= 8
PLOT := $(dir $(lastword $(MAKEFILE_LIST)))error-vs-time.gnuplot

.PHONY: all
all: $(OUT)/error-vs-time.png

$(OUT)/bench.jsonl:
	mkdir -p $(OUT)
	$(BIN)/benchmarks/umbra-bench --reference-k $(REFERENCE_K) --repeat 2 > $@.tmp
	mv $@.tmp $@

$(OUT)/item-buffer-supersampling.csv: $(OUT)/bench.jsonl
	{ echo "mode,k,seconds,pixels_differing"; \
	  jq -r 'select(.bench == "item_buffer_supersampling") | ["uniform", .k, .seconds, .pixels_differing_from_reference] | @csv' $<; \
	  jq -r 'select(.bench == "item_buffer_adaptive") | ["adaptive", .k, .seconds, .pixels_differing_from_reference] | @csv' $<; \
	} | tr -d '"' > $@.tmp
	mv $@.tmp $@

$(OUT)/render-supersampling.csv: $(OUT)/bench.jsonl
	{ echo "mode,k,samples_per_pixel,seconds,mean_abs_error"; \
	  jq -r 'select(.bench == "render_supersampling") | [.mode, .k, .samples_per_pixel, .seconds, .mean_abs_error_vs_32x32] | @csv' $<; \
	} | tr -d '"' > $@.tmp
	mv $@.tmp $@

$(OUT)/rpc-fit.csv: $(OUT)/bench.jsonl
	{ echo "sensor,grid,heights,points,seconds,check_rms_px,check_max_px"; \
	  jq -r 'select(.bench == "rpc_fit") | [.sensor, .grid, .heights, .points, .seconds, .check_rms_px, .check_max_px] | @csv' $<; \
	} | tr -d '"' > $@.tmp
	mv $@.tmp $@

$(OUT)/undistortion.csv: $(OUT)/bench.jsonl
	{ echo "model,tolerance,ns_per_ray,mean_iterations,mean_error_px,max_error_px,failed"; \
	  jq -r 'select(.bench == "undistortion_tolerance") | [.model, .tolerance, .ns_per_ray, .mean_iterations, .mean_error_px, .max_error_px, .failed] | @csv' $<; \
	} | tr -d '"' > $@.tmp
	mv $@.tmp $@

$(OUT)/rpc-localization.csv: $(OUT)/bench.jsonl
	{ echo "start,tolerance_px,us_per_point,mean_iterations,mean_error_m,max_error_m,failed"; \
	  jq -r 'select(.bench == "rpc_localization_tolerance") | [.start, .tolerance_px, .us_per_point, .mean_iterations, .mean_error_m, .max_error_m, .failed] | @csv' $<; \
	} | tr -d '"' > $@.tmp
	mv $@.tmp $@

CSVS := item-buffer-supersampling render-supersampling rpc-fit undistortion rpc-localization
$(OUT)/error-vs-time.png: $(CSVS:%=$(OUT)/%.csv) $(PLOT)
	gnuplot -e "dir='$(OUT)'; output='$@.tmp.png'; reference_k='$(REFERENCE_K)'" $(PLOT)
	mv $@.tmp.png $@
