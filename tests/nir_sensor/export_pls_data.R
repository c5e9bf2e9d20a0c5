# Test setup: exports the real NIR data sets of the R package pls (Debian r-cran-pls) as
# `label,<nm>,...` CSV into the directory given as the only argument.
#   mayonnaise.csv        162 spectra, 1100-2500 nm (4 nm), label = oil type (6 classes)
#   mayonnaise-train.csv  its training split (pls's `train` flag), cropped to 1550-1950 nm
#   mayonnaise-test.csv   its test split, cropped the same way (the NIRONE S2.0 band)
#   gasoline.csv          60 spectra, 900-1700 nm (2 nm), unlabelled
#   gasoline-grades.csv   the same, labelled by octane band: below 86, 86 to 88, 88 and above
args <- commandArgs(trailingOnly = TRUE)
if (length(args) != 1) stop("usage: export_pls_data.R OUTDIR")
out <- args[1]
dir.create(out, showWarnings = FALSE, recursive = TRUE)
suppressPackageStartupMessages(library(pls))

write_spectra <- function(labels, nir, nm, file) {
  m <- unclass(nir)
  dim(m) <- dim(nir)
  frame <- data.frame(label = labels, m, check.names = FALSE)
  names(frame) <- c("label", format(nm, trim = TRUE))
  # 17 significant digits: the C++ reader and numpy then see exactly the same doubles.
  write.csv(format(frame, digits = 17), file.path(out, file), row.names = FALSE, quote = FALSE)
}

data(mayonnaise)
nm <- 1100 + 4 * (seq_len(ncol(mayonnaise$NIR)) - 1)
labels <- paste0("oil", mayonnaise$oil.type)
write_spectra(labels, mayonnaise$NIR, nm, "mayonnaise.csv")
band <- nm >= 1550 & nm <= 1950
for (split in c("train", "test")) {
  rows <- if (split == "train") mayonnaise$train else !mayonnaise$train
  write_spectra(labels[rows], mayonnaise$NIR[rows, band, drop = FALSE], nm[band],
                paste0("mayonnaise-", split, ".csv"))
}

data(gasoline)
gnm <- as.numeric(sub(" nm", "", colnames(gasoline$NIR)))
write_spectra(rep("", nrow(gasoline$NIR)), gasoline$NIR, gnm, "gasoline.csv")
grade <- cut(gasoline$octane, c(-Inf, 86, 88, Inf), right = FALSE,
             labels = c("octane-below-86", "octane-86-88", "octane-88-up"))
write_spectra(as.character(grade), gasoline$NIR, gnm, "gasoline-grades.csv")
