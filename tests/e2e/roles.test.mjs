// www/app/roles.js on its own (no browser): the clip list's role guesses.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { rolesFromNames, sameRole } from '../../www/app/roles.js';

/** A loaded clip as app.js holds it, with the Worker's name guess. */
function clip(content, role, roleSource = 'name') {
  return { roleSource, summary: { role, guess: content === null ? null : { content, style: 'x', take: 1 } } };
}
const NEUTRAL = { role: 'neutral' };
const OLD = { role: 'styled', attribute: 'elderish' };
const TEST = { role: 'test' };

test('a name\'s neutral or styled guess holds where the list has both kinds of that content', () => {
  const walkN = clip('walk', NEUTRAL), walkO = clip('walk', OLD), kickN = clip('kick', NEUTRAL), oddS = clip('hvha', { role: 'styled', attribute: 'rep1' });
  const roles = rolesFromNames([walkN, walkO, kickN, oddS]);
  assert.deepEqual(roles.get(walkN), NEUTRAL);
  assert.deepEqual(roles.get(walkO), OLD);
  assert.deepEqual(roles.get(kickN), TEST, 'a neutral take with no styled one of its content is to be filtered');
  assert.deepEqual(roles.get(oddS), TEST, 'a styled guess with no neutral take of its content is to be filtered');
});

test('the guess follows the list: a neutral walk alone is a test clip until a styled walk comes', () => {
  const walkN = clip('walk', NEUTRAL);
  assert.deepEqual(rolesFromNames([walkN]).get(walkN), TEST);
  assert.deepEqual(rolesFromNames([walkN, clip('walk', OLD)]).get(walkN), NEUTRAL);
});

test('roles the user set or a source gave are left alone, but count as what their names say', () => {
  const edited = clip('walk', OLD, 'user'), given = clip('walk', NEUTRAL, 'given'), walkN = clip('walk', NEUTRAL);
  const roles = rolesFromNames([edited, given, walkN]);
  assert.equal(roles.has(edited), false);
  assert.equal(roles.has(given), false);
  assert.deepEqual(roles.get(walkN), NEUTRAL);
});

test('a clip not loaded yet, or a name with no structure, gets no guess or test', () => {
  const loading = { roleSource: 'name', summary: null }, plain = clip(null, TEST);
  const roles = rolesFromNames([loading, plain]);
  assert.equal(roles.has(loading), false);
  assert.deepEqual(roles.get(plain), TEST);
});

test('sameRole compares role and attribute', () => {
  assert.ok(sameRole(OLD, { role: 'styled', attribute: 'elderish' }));
  assert.ok(!sameRole(OLD, { role: 'styled', attribute: 'sad-looking' }));
  assert.ok(sameRole(TEST, { role: 'test' }));
  assert.ok(!sameRole(TEST, NEUTRAL));
});
