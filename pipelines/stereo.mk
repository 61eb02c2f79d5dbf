# One stereo pair through the evaluation loop (seed §4.1, Fig. 16-17): plan a pair, render it with its
# correspondence truth, run the algorithm under test on it, turn its disparity into a DSM through the cameras it
# was given, and score both against the model (umbra-eval-disparity, umbra-eval-dsm). -j safe; `make -n` shows it.
#   make -f pipelines/stereo.mk VIEWS=... MESH=... FRAME=... OUT=...      (pipelines/giza-stereo.mk sets them)
# The algorithm is a make variable: any command that reads $(LEFT_IMAGE) and $(RIGHT_IMAGE) (their cameras are in
# $(PAIR)) and writes $(ALGORITHM_OUTPUT): a disparity map (float TIFF, NaN where unmatched; left x matches right
# x - d, or y - d with AXIS=y), or with ALGORITHM_WRITES=dsm a DSM on the grid of $(MODEL_DSM).
include $(dir $(lastword $(MAKEFILE_LIST)))common.mk
.SECONDARY:

BIN ?= build
OUT ?= stereo-out
VIEWS ?=
MESH ?=
FRAME ?=
# The real view both images take their texture from: one source, so that the pair's only parallax is the model's
# (two photos would each paint their own unmodelled relief on the model, and a matcher would find it). Empty: all
# (right for a model that is exact, as the sample's is).
SOURCE ?=
# umbra-plan's subcommand and options; LEFT and RIGHT are the views it names.
NAME ?= pair
PLAN ?= stereo --target 0 0 0 --distance 3000 --base-to-height 0.3 --rectified --centred --width 1600 --height 1600 --focal 6000
LEFT ?= $(NAME)-left
RIGHT ?= $(NAME)-right
AXIS ?= x
RENDER_OPTIONS ?=
# A folder of the real views' item buffers (umbra-itembuf --out-dir for VIEWS and MESH): every render reuses
# them (checked against a few rays) instead of casting them again. Empty: each render casts its own.
SOURCE_BUFFERS ?=
CELL ?= 1
# The disparity range the algorithm searches: a user's prior on the scene's relief (as s2p takes one from SRTM).
DMIN ?= -8
DMAX ?= 96
# The model's DSM cells the estimate may be shifted by before scoring (DFC2019: a few cells).
MAX_SHIFT ?= 3

PAIR := $(OUT)/pair.jsonl
LEFT_IMAGE := $(OUT)/left.tif
RIGHT_IMAGE := $(OUT)/right.tif
MODEL_DSM := $(OUT)/model-dsm.tif
ALGORITHM_OUTPUT = $(OUT)/algorithm-output.partial.tif
ALGORITHM ?= $(BIN)/algorithms/sgbm-disparity $(LEFT_IMAGE) $(RIGHT_IMAGE) -o $(ALGORITHM_OUTPUT) \
  --min-disparity $(DMIN) --max-disparity $(DMAX) --axis $(AXIS)
ALGORITHM_WRITES ?= disparity

LEFT_TRUTH := object,mask
RENDER := $(BIN)/tools/umbra-render --views $(VIEWS) --mesh $(MESH) --frame $(FRAME) --new $(PAIR) $(if $(SOURCE),--only $(SOURCE)) \
  $(if $(SOURCE_BUFFERS),--source-buffers $(SOURCE_BUFFERS)) $(RENDER_OPTIONS)

ifeq ($(ALGORITHM_WRITES),disparity)
SCORES := $(OUT)/disparity-score.json $(OUT)/dsm-score.json
else ifeq ($(ALGORITHM_WRITES),dsm)
SCORES := $(OUT)/dsm-score.json
else
$(error ALGORITHM_WRITES is '$(ALGORITHM_WRITES)': expected disparity or dsm)
endif

.PHONY: all
all: $(OUT)/summary.json $(OUT)/report.html

$(PAIR):
	@test -n "$(VIEWS)" -a -n "$(MESH)" -a -n "$(FRAME)" || \
	  { echo "stereo.mk: set VIEWS, MESH and FRAME (the real views, the model, its georeferenced frame)" >&2; exit 1; }
	mkdir -p $(OUT)/timings
	$(BIN)/tools/umbra-plan $(PLAN) --name $(NAME) -o $@

$(LEFT_IMAGE) $(OUT)/left.disparity.tif $(OUT)/left.pair-visibility.png $(OUT)/left.json $(OUT)/timings/render-left.json &: $(PAIR)
	$(call timed,$(OUT)/timings/render-left.json,$(RENDER) --new-view $(LEFT) --pair $(RIGHT) --pair-axis $(AXIS) \
	  -o $(LEFT_IMAGE) --truth $(LEFT_TRUTH) --previews -q > $(OUT)/left.json.tmp)
	mv $(OUT)/left.json.tmp $(OUT)/left.json

$(RIGHT_IMAGE) $(OUT)/right.json $(OUT)/timings/render-right.json &: $(PAIR)
	$(call timed,$(OUT)/timings/render-right.json,$(RENDER) --new-view $(RIGHT) -o $(RIGHT_IMAGE) -q > $(OUT)/right.json.tmp)
	mv $(OUT)/right.json.tmp $(OUT)/right.json

$(MODEL_DSM) $(OUT)/model-objects.tif $(OUT)/model-dsm.json &: $(MESH) $(FRAME)
	mkdir -p $(OUT)/timings
	$(BIN)/tools/umbra-ortho --mesh $(MESH) --frame $(FRAME) --cell $(CELL) --dsm $(MODEL_DSM) \
	  --objects $(OUT)/model-objects.tif > $(OUT)/model-dsm.json.tmp
	mv $(OUT)/model-dsm.json.tmp $(OUT)/model-dsm.json

# The algorithm writes to a scratch name; only a finished, non-empty output takes the real one.
$(OUT)/algorithm-output.tif: $(LEFT_IMAGE) $(RIGHT_IMAGE) $(MODEL_DSM)
	rm -f $(ALGORITHM_OUTPUT)
	$(call timed,$(OUT)/timings/algorithm.json,$(ALGORITHM) > $(OUT)/algorithm.log.tmp 2>&1 || \
	  { cat $(OUT)/algorithm.log.tmp >&2; rm -f $(ALGORITHM_OUTPUT); echo "stereo.mk: the algorithm failed (log above)" >&2; exit 1; })
	@test -s $(ALGORITHM_OUTPUT) || { echo "stereo.mk: the algorithm wrote nothing to $(ALGORITHM_OUTPUT)" >&2; exit 1; }
	mv $(OUT)/algorithm.log.tmp $(OUT)/algorithm.log
	mv $(ALGORITHM_OUTPUT) $@

$(OUT)/disparity-score.json: $(OUT)/algorithm-output.tif $(OUT)/left.disparity.tif
	$(BIN)/tools/umbra-eval-disparity --estimate $< --truth $(OUT)/left.disparity.tif \
	  --visibility $(OUT)/left.pair-visibility.png --preview $(OUT)/disparity-error.png -o $@

ifeq ($(ALGORITHM_WRITES),disparity)
$(OUT)/dsm.tif $(OUT)/triangulation.json $(OUT)/timings/triangulate.json &: $(OUT)/algorithm-output.tif $(MODEL_DSM)
	$(call timed,$(OUT)/timings/triangulate.json,$(BIN)/tools/umbra-triangulate --views $(PAIR) --left $(LEFT) \
	  --right $(RIGHT) --frame $(FRAME) --disparity $< --axis $(AXIS) --like $(MODEL_DSM) -o $(OUT)/dsm.tif \
	  > $(OUT)/triangulation.json.tmp)
	mv $(OUT)/triangulation.json.tmp $(OUT)/triangulation.json
else
$(OUT)/dsm.tif: $(OUT)/algorithm-output.tif
	cp $< $@
endif

$(OUT)/dsm-score.json: $(OUT)/dsm.tif $(MODEL_DSM)
	$(BIN)/tools/umbra-eval-dsm --reference $(MODEL_DSM) --estimate $< --objects $(OUT)/model-objects.tif --mesh $(MESH) \
	  --max-shift $(MAX_SHIFT) --preview $(OUT)/dsm-error.png --error-map $(OUT)/dsm-error.tif -o $@

# Every output of the rules with several: make looks only at the targets something needs, so one left missing
# by a run killed between two renames would otherwise never be made again.
SIDE_OUTPUTS := $(OUT)/left.disparity.tif $(OUT)/left.pair-visibility.png $(OUT)/left.json \
  $(OUT)/timings/render-left.json $(OUT)/right.json $(OUT)/timings/render-right.json $(OUT)/model-objects.tif \
  $(OUT)/model-dsm.json
ifeq ($(ALGORITHM_WRITES),disparity)
SIDE_OUTPUTS += $(OUT)/triangulation.json $(OUT)/timings/triangulate.json
endif

# Scores and timings (seconds per stage) in one file.
$(OUT)/summary.json: $(SCORES) $(SIDE_OUTPUTS)
	{ for f in $(SCORES); do jq -c --arg k "$$(basename $$f .json)" '{($$k): .}' $$f; done; \
	  for f in $(OUT)/timings/*.json; do jq -c --arg k "$$(basename $$f .json)" '{timings: {($$k): .seconds}}' $$f; done; } \
	  | jq -s --arg algorithm '$(ALGORITHM)' 'reduce .[] as $$x ({algorithm: $$algorithm}; . * $$x)' > $@.tmp
	mv $@.tmp $@
	@jq -c '{disparity_px: .["disparity-score"].visible.mean_error_px, dsm_mae_m: .["dsm-score"].all.mae_m, dsm_rmse_m: .["dsm-score"].all.rmse_m}' $@

# The page to look at: inputs, renders, truth, the algorithm's output, error maps, metrics and timings.
$(OUT)/report.html $(OUT)/report.json &: $(OUT)/summary.json
	$(BIN)/tools/umbra-report --run $(OUT) --views $(VIEWS) $(if $(SOURCE),--view $(SOURCE)) --title 'Evaluation run: $(notdir $(OUT))' > $(OUT)/report.json.tmp
	mv $(OUT)/report.json.tmp $(OUT)/report.json
