# Build every example with pattern rules and the depfiles matc writes: touching
# a texture, or a library a material imports (directly or not), rebuilds only
# the materials that read it.
#   make -C examples MATC=path/to/matc MATCFLAGS="-I ../shared"
# Libraries (files of nodes only, which matc build refuses: E005) live in
# folders below, so the wildcard does not build them on their own.
MATC ?= matc
MATCFLAGS ?=
OUT ?= build
# scenes.mat holds the example scenes (no material): each example is built in
# one with `matc build FILE.mat scenes.mat --scene NAME`, not on its own.
SOURCES := $(sort $(filter-out scenes.mat,$(wildcard *.mat)))
STAMPS := $(SOURCES:%.mat=$(OUT)/%.stamp)

all: $(STAMPS)

# One .mat file may hold several materials, so a stamp stands for its outputs.
$(OUT)/%.stamp: %.mat
	$(MATC) build $(MATCFLAGS) $< -o $(OUT) --depfile $(OUT)/$*.d -MT $@
	@touch $@

clean:
	rm -rf $(OUT)

.PHONY: all clean

-include $(STAMPS:.stamp=.d)
