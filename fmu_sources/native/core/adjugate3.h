/* adj(m) and det(m) of a 3x3 matrix, cofactor by cofactor in the order of
 * mgsta_cosim/equations/robot.adjugate3: the plant's M^-1 and the implicit
 * controller's solve both use it. Header only (each model keeps a static
 * copy, nothing is exported). */
#ifndef ADJUGATE3_H
#define ADJUGATE3_H

/* Write adj(m) into adj; returns det(m) = m[0] . (first column of adj). */
static double adjugate3(const double m[3][3], double adj[3][3]) {
    adj[0][0] = m[1][1] * m[2][2] - m[1][2] * m[2][1];
    adj[1][0] = m[1][2] * m[2][0] - m[1][0] * m[2][2];
    adj[2][0] = m[1][0] * m[2][1] - m[1][1] * m[2][0];
    adj[0][1] = m[0][2] * m[2][1] - m[0][1] * m[2][2];
    adj[1][1] = m[0][0] * m[2][2] - m[0][2] * m[2][0];
    adj[2][1] = m[0][1] * m[2][0] - m[0][0] * m[2][1];
    adj[0][2] = m[0][1] * m[1][2] - m[0][2] * m[1][1];
    adj[1][2] = m[0][2] * m[1][0] - m[0][0] * m[1][2];
    adj[2][2] = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    return m[0][0] * adj[0][0] + m[0][1] * adj[1][0] + m[0][2] * adj[2][0];
}

#endif
