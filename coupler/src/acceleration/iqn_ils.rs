//! IQN-ILS: interface quasi-Newton with an approximation of the inverse Jacobian from a
//! least-squares model (Degroote, Bathe & Vierendeels 2009, Comput. Struct. 87:793–801), in
//! the form preCICE implements it (`BaseQNAcceleration`, `IQNILSAcceleration`; coupling.md §2).
//!
//! With `r_k = x̃_k − x_k` over the primary fields, the columns
//! `V = [Δr_k, Δr_{k−1}, …]`, `Δr_k = r_k − r_{k−1}`, and `W = [Δx̃_k, …]`,
//! `Δx̃_k = x̃_k − x̃_{k−1}` (whole vector), newest first, collected inside the window and kept
//! from up to `windows_reused` past windows, the update is
//!
//! `c = argmin ‖V c + r_k‖₂`,  `x_{k+1} = x̃_k + W c`.
//!
//! The least-squares problem is solved by a QR factorisation of V from modified Gram–Schmidt
//! with re-orthogonalisation, newest column first; a column whose orthogonal part is below
//! `filter · ‖column‖` is removed for good (preCICE's QR2 filter, which never removes the
//! newest information). Without any column (first iteration of the run, or every column
//! filtered) the step is a constant relaxation with ω_init.
//!
//! Differences from preCICE, on purpose: one set of primary data without preconditioning
//! (serial scheme, displacement-like data of one unit); with `windows_reused = 0` the columns
//! are dropped at the end of each window, so the first iteration of a window is a constant
//! relaxation (preCICE keeps them for that one step); the QR is recomputed at each iteration
//! (cost ~ 4 m q² flops for m primary values and q columns) instead of updated.

use std::ops::Range;

use super::{Acceleration, AccelerationState, CouplingError, InterfaceLayout, dot, gather};

/// Parameters of [`IqnIls`] (see [`super::AccelerationParams::IqnIls`] for their meaning and
/// defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IqnIlsParams {
    /// Constant relaxation when there is no column.
    pub omega_init: f64,
    /// Most columns kept.
    pub max_columns: usize,
    /// Past windows whose columns are kept.
    pub windows_reused: usize,
    /// QR2 filter threshold (relative).
    pub filter: f64,
}

/// IQN-ILS state: the columns and the previous iterate of the window.
#[derive(Debug, Clone)]
pub struct IqnIls {
    params: IqnIlsParams,
    primary: Vec<Range<usize>>,
    /// Columns Δr (primary length), newest first.
    v: Vec<Vec<f64>>,
    /// Columns Δx̃ (full length), newest first.
    w: Vec<Vec<f64>>,
    /// Window each column was made in.
    tag: Vec<u64>,
    window: u64,
    r_prev: Option<Vec<f64>>,
    x_tilde_prev: Vec<f64>,
    last_omega: Option<f64>,
    filtered: usize,
    // Scratch.
    r: Vec<f64>,
    q: Vec<Vec<f64>>,
}

impl IqnIls {
    /// IQN-ILS for an interface of `layout`.
    pub fn new(params: IqnIlsParams, layout: &InterfaceLayout) -> Self {
        Self {
            params,
            primary: layout.primary_ranges(),
            v: Vec::new(),
            w: Vec::new(),
            tag: Vec::new(),
            window: 0,
            r_prev: None,
            x_tilde_prev: Vec::new(),
            last_omega: None,
            filtered: 0,
            r: Vec::new(),
            q: Vec::new(),
        }
    }

    /// Number of columns in the model now.
    pub fn columns(&self) -> usize {
        self.v.len()
    }

    /// Columns removed by the filter so far.
    pub fn filtered_columns(&self) -> usize {
        self.filtered
    }

    fn remove_column(&mut self, j: usize) {
        self.v.remove(j);
        self.w.remove(j);
        self.tag.remove(j);
    }

    /// QR of V by modified Gram–Schmidt (two passes), newest column first, dropping filtered
    /// columns; returns R as rows of the upper triangle (`r[i][j]`, j ≥ i) and fills `self.q`.
    fn factorise(&mut self) -> Vec<Vec<f64>> {
        let mut j = 0;
        let mut r_cols: Vec<Vec<f64>> = Vec::new();
        self.q.clear();
        while j < self.v.len() {
            let col = &self.v[j];
            let norm = dot(col, col).sqrt();
            let mut u = col.clone();
            let mut coeff = vec![0.0; self.q.len()];
            for _pass in 0..2 {
                for (i, qi) in self.q.iter().enumerate() {
                    let s = dot(qi, &u);
                    coeff[i] += s;
                    for (uk, qk) in u.iter_mut().zip(qi) {
                        *uk -= s * qk;
                    }
                }
            }
            let orth = dot(&u, &u).sqrt();
            let keep = norm > 0.0 && orth > 0.0 && orth >= self.params.filter * norm;
            if !keep {
                self.remove_column(j);
                self.filtered += 1;
                continue;
            }
            for uk in &mut u {
                *uk /= orth;
            }
            coeff.push(orth);
            r_cols.push(coeff);
            self.q.push(u);
            j += 1;
        }
        r_cols
    }
}

impl Acceleration for IqnIls {
    fn name(&self) -> &'static str {
        "iqn-ils"
    }

    fn next(
        &mut self,
        _k: usize,
        x: &[f64],
        x_tilde: &[f64],
        x_next: &mut [f64],
    ) -> Result<(), CouplingError> {
        // Primary residual r_k.
        let mut xp = Vec::new();
        gather(&self.primary, x_tilde, &mut self.r);
        gather(&self.primary, x, &mut xp);
        for (ri, xi) in self.r.iter_mut().zip(&xp) {
            *ri -= xi;
        }
        if let Some(r_prev) = &self.r_prev {
            let dv: Vec<f64> = self.r.iter().zip(r_prev).map(|(a, b)| a - b).collect();
            let dw: Vec<f64> = x_tilde
                .iter()
                .zip(&self.x_tilde_prev)
                .map(|(a, b)| a - b)
                .collect();
            self.v.insert(0, dv);
            self.w.insert(0, dw);
            self.tag.insert(0, self.window);
            self.v.truncate(self.params.max_columns);
            self.w.truncate(self.params.max_columns);
            self.tag.truncate(self.params.max_columns);
        }
        self.r_prev = Some(self.r.clone());
        self.x_tilde_prev.clear();
        self.x_tilde_prev.extend_from_slice(x_tilde);

        let r_cols = self.factorise();
        if r_cols.is_empty() {
            let w = self.params.omega_init;
            for ((n, &xi), &ti) in x_next.iter_mut().zip(x).zip(x_tilde) {
                *n = xi + w * (ti - xi);
            }
            self.last_omega = Some(w);
            return Ok(());
        }
        // R c = −Qᵀ r, back substitution (r_cols[j][i] = R_ij, i ≤ j).
        let q = r_cols.len();
        let z: Vec<f64> = self.q.iter().map(|qi| -dot(qi, &self.r)).collect();
        let mut c = vec![0.0; q];
        for i in (0..q).rev() {
            let mut s = z[i];
            for (j, cj) in c.iter().enumerate().skip(i + 1) {
                s -= r_cols[j][i] * cj;
            }
            c[i] = s / r_cols[i][i];
        }
        if c.iter().any(|v| !v.is_finite()) {
            return Err(CouplingError::NonFinite(
                "IQN-ILS least-squares coefficients".to_owned(),
            ));
        }
        // x_{k+1} = x̃_k + W c.
        x_next.copy_from_slice(x_tilde);
        for (cj, wj) in c.iter().zip(&self.w) {
            for (n, wv) in x_next.iter_mut().zip(wj) {
                *n += cj * wv;
            }
        }
        self.last_omega = None;
        Ok(())
    }

    fn accept_window(&mut self) {
        self.r_prev = None;
        self.x_tilde_prev.clear();
        self.window += 1;
        let oldest = self
            .window
            .saturating_sub(self.params.windows_reused as u64);
        let mut j = 0;
        while j < self.tag.len() {
            if self.tag[j] < oldest {
                self.remove_column(j);
            } else {
                j += 1;
            }
        }
    }

    fn last_omega(&self) -> Option<f64> {
        self.last_omega
    }

    fn export_state(&self) -> AccelerationState {
        AccelerationState::IqnIls {
            v: self.v.clone(),
            w: self.w.clone(),
            tag: self.tag.clone(),
            window: self.window,
            filtered: self.filtered,
            last_omega: self.last_omega,
        }
    }

    fn import_state(&mut self, state: AccelerationState) -> Result<(), CouplingError> {
        let AccelerationState::IqnIls {
            v,
            w,
            tag,
            window,
            filtered,
            last_omega,
        } = state
        else {
            return Err(state.mismatch("IQN-ILS"));
        };
        let m: usize = self.primary.iter().map(|r| r.len()).sum();
        let full = self.primary.iter().map(|r| r.end).max().unwrap_or(0);
        if v.len() != w.len()
            || v.len() != tag.len()
            || v.iter().any(|c| c.len() != m)
            || w.iter().any(|c| c.len() < full)
        {
            return Err(CouplingError::Parameter(
                "restart: the saved IQN-ILS columns do not fit this interface".to_owned(),
            ));
        }
        self.v = v;
        self.w = w;
        self.tag = tag;
        self.window = window;
        self.filtered = filtered;
        self.last_omega = last_omega;
        self.r_prev = None;
        self.x_tilde_prev.clear();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> IqnIlsParams {
        IqnIlsParams {
            omega_init: 0.1,
            max_columns: 50,
            windows_reused: 2,
            filter: 1e-10,
        }
    }

    /// On a linear map in n unknowns the secant model is exact after n independent columns:
    /// IQN-ILS reaches the fixed point in at most n + 1 iterations (like GMRES).
    #[test]
    fn linear_problem_converges_in_n_plus_one_steps() {
        let n = 6;
        // H(x) = A x + b with a non-symmetric A, spectral radius > 1 (plain iteration diverges).
        let a = |i: usize, j: usize| -> f64 {
            if i == j {
                -2.0 - i as f64
            } else {
                0.3 * ((i * 7 + j * 3) % 5) as f64 - 0.6
            }
        };
        let b: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
        let h = |x: &[f64]| -> Vec<f64> {
            (0..n)
                .map(|i| (0..n).map(|j| a(i, j) * x[j]).sum::<f64>() + b[i])
                .collect()
        };
        let layout = InterfaceLayout::single(n);
        let mut qn = IqnIls::new(params(), &layout);
        let mut x = vec![0.0; n];
        let mut next = vec![0.0; n];
        let mut its = 0;
        loop {
            let xt = h(&x);
            let res: f64 = xt
                .iter()
                .zip(&x)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt();
            its += 1;
            if res < 1e-10 {
                break;
            }
            assert!(
                its <= n + 2,
                "not converged after {its} iterations, residual {res}"
            );
            qn.next(its - 1, &x, &xt, &mut next).unwrap();
            x.copy_from_slice(&next);
        }
        assert!(its <= n + 2, "{its}");
        assert_eq!(qn.filtered_columns(), 0);
    }

    #[test]
    fn columns_of_old_windows_are_dropped() {
        let layout = InterfaceLayout::single(3);
        let mut qn = IqnIls::new(params(), &layout);
        let mut next = [0.0; 3];
        for window in 0..5 {
            qn.next(0, &[0.0; 3], &[1.0, 2.0, 3.0], &mut next).unwrap();
            qn.next(
                1,
                &next.clone(),
                &[1.5, 2.0 + window as f64, 2.0],
                &mut next,
            )
            .unwrap();
            qn.accept_window();
            // Each window adds one column; two windows are reused.
            assert_eq!(qn.columns(), (window + 1).min(2));
        }
    }
}
