# A dataset at cluster scale: N new views x M suns x K sensor settings from one settings file (docs/datasets.md),
# one umbra-render per image with its ground truth. Every render is written into a scratch folder that takes its
# real name only when complete; `make -j` safe; incremental (a changed sun re-renders only the images under it;
# `make -n` shows which). SLURM=1 runs each render through srun on the cluster's scheduler.
#   make -f pipelines/dataset.mk SETTINGS=samples/datasets/sample.json OUT=demo-out/dataset -j4
#   make -f pipelines/dataset.mk SETTINGS=... OUT=... SLURM=1 SRUN_OPTIONS='--partition=batch' -j64
include $(dir $(lastword $(MAKEFILE_LIST)))common.mk

BIN ?= build
SETTINGS ?=
OUT ?= dataset-out
SLURM ?= 0
SRUN_OPTIONS ?=
ifeq ($(SETTINGS),)
$(error dataset.mk: set SETTINGS=FILE, the dataset's settings (docs/datasets.md))
endif
RUN := $(if $(filter 1,$(SLURM)),srun --quiet --job-name=umbra-render --nodes=1 --ntasks=1 $(SRUN_OPTIONS))

.PHONY: all
all: $(OUT)/index.jsonl

# The settings laid out for make (umbra-dataset): parts rewritten only when they change, and the fragment that
# names every render; make reads the fragment again whenever the settings change.
$(OUT)/dataset.mk: $(SETTINGS) $(BIN)/tools/umbra-dataset
	mkdir -p $(OUT)
	$(BIN)/tools/umbra-dataset --settings $(SETTINGS) --out-dir $(OUT) > $(OUT)/layout.json.tmp
	mv $(OUT)/layout.json.tmp $(OUT)/layout.json
include $(OUT)/dataset.mk

# One image with its truth: rendered into DIR.partial, which becomes DIR when umbra-render has written everything.
$(DATASET_RENDERS):
	rm -rf $(@D).partial
	mkdir -p $(@D).partial
	$(RUN) $(BIN)/tools/umbra-render $(DATASET_SCENE_OPTIONS) $(ITEM_ARGUMENTS) --truth $(DATASET_TRUTH) \
	  --previews -q -o $(@D).partial/image.$(DATASET_FORMAT) > $(@D).partial/render.json || { rm -rf $(@D).partial; exit 1; }
	rm -rf $(@D)
	mv $(@D).partial $(@D)

# Every image of the dataset, one JSON line each: its view, sun, sensor setting, files and render figures.
$(OUT)/index.jsonl: $(DATASET_RENDERS) pipelines/dataset-index.jq
	for f in $(DATASET_RENDERS); do \
	  item=$${f#$(OUT)/renders/}; jq -c --arg item "$${item%/render.json}" -f pipelines/dataset-index.jq $$f; \
	done > $@.tmp
	mv $@.tmp $@
	@echo "dataset: $$(wc -l < $@) images in $(OUT)/renders"
