#!/usr/bin/env Rscript
## Peers for entropy_bench.py on the same sample files: ks (Duong) kernel density with plug-in
## bandwidth (hpi in 1-D = KernSmooth::dpik; Hpi full plug-in matrix in d > 1), leave-one-out
## resubstitution entropy via fhat_{-i} = (N fhat(x_i) - K_H(0))/(N-1) (as in
## shared/peers/entropy/baseline_ks.R), and FNN k-NN: entropy() (Kozachenko-Leonenko) and
## KL.divergence() (Wang-Kulkarni-Verdu).  Prints tool,method,case,N,rep,estimate,time_ms.
suppressMessages({library(ks); library(FNN)})
args <- commandArgs(TRUE)
man <- read.table(args[1], stringsAsFactors = FALSE)
cat("tool,method,case,N,rep,estimate,time_ms\n")
tm <- function(expr) { t <- system.time(v <- expr)[["elapsed"]]; c(v, 1e3 * t) }
emit <- function(tool, m, r, v) cat(sprintf("%s,%s,%s,%d,%d,%.10g,%.3f\n", tool, m, r[1], as.integer(r[2]), as.integer(r[3]), v[1], v[2]))
loo_entropy <- function(x) {
  x <- as.matrix(x); d <- ncol(x); N <- nrow(x)
  if (d == 1) { h <- hpi(x[, 1]); f <- kde(x[, 1], h = h, eval.points = x[, 1])$estimate; K0 <- dnorm(0, sd = h) }
  else { H <- Hpi(x); f <- kde(x, H = H, eval.points = x)$estimate; K0 <- (2 * pi)^(-d / 2) * det(H)^(-1 / 2) }
  floo <- (N * f - K0) / (N - 1)
  if (any(!(floo > 0))) return(NaN)  # binned LOO went non-positive: counted as a failure
  -mean(log(floo))
}
kde_kl <- function(x, y) {
  x <- as.matrix(x); y <- as.matrix(y); d <- ncol(x); N <- nrow(x)
  if (d == 1) { hq <- hpi(y[, 1]); fq <- kde(y[, 1], h = hq, eval.points = x[, 1])$estimate }
  else { fq <- kde(y, H = Hpi(y), eval.points = x)$estimate }
  -loo_entropy(x) - mean(log(fq))
}
for (i in seq_len(nrow(man))) {
  r <- man[i, ]; N <- as.integer(r[2]); x <- as.matrix(read.table(r[[4]])); d <- ncol(x)
  big <- d >= 4 || (d == 3 && N > 2000) || (d == 2 && N > 10000)  # ks Hpi + kde: 4-D > 4 GB; 2-D ~2 s/call
  if (r[[5]] == "-") {
    if (!big) { v <- tryCatch(tm(loo_entropy(x)), error = function(e) c(NA, NA)); emit("ks", "kde_loo_hpi", r, v) }
    for (k in c(1, 4)) { v <- tm(FNN::entropy(x, k = k)[k]); emit("FNN", paste0("entropy_k", k), r, v) }
  } else {
    y <- as.matrix(read.table(r[[5]]))
    if (!big) { v <- tryCatch(tm(kde_kl(x, y)), error = function(e) c(NA, NA)); emit("ks", "kde_loo_hpi", r, v) }
    for (k in c(1, 4)) { v <- tm(FNN::KL.divergence(x, y, k = k)[k]); emit("FNN", paste0("KL.divergence_k", k), r, v) }
  }
}
